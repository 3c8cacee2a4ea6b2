"""Where motion files are found: PAL's ARI v1 library beside the checkout, or the twin's own."""

from __future__ import annotations

import os
from pathlib import Path

from ari_twin.models import ARI_MJCF_DIR

TWIN_MOTIONS = ARI_MJCF_DIR / "motions" / "twin_motions.yaml"
# PAL's play_motion library for ARI v1 (BSD) is not shipped; it is read from the shared folder beside
# a checkout (`../shared/ari/ari_v1_motions.yaml`) or from $ARI_TWIN_PAL_MOTIONS.
_PAL_RELATIVE = Path("shared") / "ari" / "ari_v1_motions.yaml"
PAL_DEMO_MOTIONS = ("start_ari", "wave", "nod", "show_left", "show_right", "look_around", "bow")
TWIN_DEMO_MOTIONS = ("home", "greet", "nod_yes", "look_left_right")


def pal_motions_path() -> Path | None:
    """PAL's ARI v1 motion file if it can be found, else None."""
    candidates = [Path(os.environ["ARI_TWIN_PAL_MOTIONS"])] if "ARI_TWIN_PAL_MOTIONS" in os.environ else []
    for root in (Path.cwd(), Path(__file__).resolve().parents[1]):
        candidates.append(root.parent / _PAL_RELATIVE)
    return next((p for p in candidates if p.is_file()), None)


def default_motions_path() -> Path:
    """PAL's library when available, otherwise the twin's own motions."""
    return pal_motions_path() or TWIN_MOTIONS
