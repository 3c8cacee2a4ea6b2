"""ARI's MJCF model files and physical constants.

The model folder ships inside the installed package, so `ARI_XML` and `SCENE_XML` resolve both in a
checkout and after `pip install .`.
"""

from pathlib import Path

ARI_MJCF_DIR = Path(__file__).resolve().parent / "ari_mjcf"
ARI_XML = ARI_MJCF_DIR / "ari.xml"
SCENE_XML = ARI_MJCF_DIR / "scene.xml"
