"""What ARI performs of generated gestures (issue 14): held-out corpus sentences, three to an utterance, by
speakers drawn at random, generated, retargeted from ARI's home pose and smoothed; the arm bone direction
errors of the IK frames and of the smoothed trajectory at the poses' times (median per utterance), the
trajectory's joint limit violations, and the time taken per second of speech.

Run: `.venv/bin/python -m benchmarks.gesture_performed [CHECKPOINT]` (default: the committed generator).
Writes `results/gesture_performed.json`.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

from ari_twin.base.atomic import atomic_output
from ari_twin.gesture_retarget.limit_check import check_trajectory
from ari_twin.gesture_retarget.pose_format import POSE_FPS, PoseSequence
from ari_twin.gesture_retarget.retarget import ARM_BONE_COLUMNS, home_configuration, retarget
from ari_twin.learning.gesture.conversation import held_out_sentences
from ari_twin.learning.gesture.synthesis import DEFAULT_GENERATOR, GestureSynthesiser
from ari_twin.models import SCENE_XML
from ari_twin.sim.robot import load_model

UTTERANCES = 12
SENTENCES_PER_UTTERANCE = 3  # about 10 s of speech
SEED = 5
OUT = Path("results/gesture_performed.json")


def main() -> None:
    """Generate, retarget and measure every utterance; print a row each and the medians; write the file."""
    checkpoint = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_GENERATOR
    torch.set_num_threads(1)
    synthesiser = GestureSynthesiser(checkpoint)
    model = load_model(SCENE_XML)
    sentences = held_out_sentences()
    rng = np.random.default_rng(SEED)
    rows = []
    for k in range(UTTERANCES):
        text = " ".join(sentences[j] for j in rng.choice(len(sentences), SENTENCES_PER_UTTERANCE, replace=False))
        speaker = int(rng.integers(0, synthesiser.speakers))
        directions, words = synthesiser.poses(text, speaker=speaker, seed=k)
        start = time.perf_counter()
        result = retarget(PoseSequence(directions, POSE_FPS), model, begin_at=home_configuration())
        seconds = time.perf_counter() - start
        rows.append(
            {
                "speaker": speaker,
                "speech_s": round(words[-1].end_s, 2),
                "ik_arm_error_median_deg": round(float(np.median(result.residual_deg[:, ARM_BONE_COLUMNS])), 2),
                "performed_arm_error_median_deg": round(float(np.median(result.performed_deg[:, ARM_BONE_COLUMNS])), 2),
                "max_clearance_m": round(float(result.clearance_m.max()), 3),
                "limit_violations": len(check_trajectory(result.trajectory)),
                "retarget_s_per_speech_s": round(seconds / words[-1].end_s, 3),
            }
        )
        print(k, rows[-1], flush=True)
    summary = {
        name: float(np.median([r[name] for r in rows]))
        for name in ("ik_arm_error_median_deg", "performed_arm_error_median_deg", "retarget_s_per_speech_s")
    }
    summary["limit_violations"] = sum(r["limit_violations"] for r in rows)
    report = {"command": "python -m benchmarks.gesture_performed", "seed": SEED, "median": summary, "utterances": rows}
    with atomic_output(OUT) as tmp:
        tmp.write_text(json.dumps(report, indent=2) + "\n")
    print("median over utterances:", summary)


if __name__ == "__main__":
    main()
