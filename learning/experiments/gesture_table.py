"""The gesture table (issue 14, after D6.5's Table 5.1): generators and baselines on the test split.

Run: `python -m ari_twin.learning.experiments.gesture_table --corpus data/gesture_corpus
--autoencoder runs/gesture/autoencoder.pt --generators NAME=CHECKPOINT ... [--out results/gesture_generation]`.
Every row starts from the test samples' own 4 seed poses and gives the other 30:
- each generator (its style the speaker's mu), and the same generator with the test texts shuffled among
  the samples (the text-use check: worse MAEJ and FGD than with the right texts, else the text is ignored);
- the mean pose (the training mean, every frame); a random training clip; the nearest neighbour by
  sentence embedding (the training sample whose pooled MiniLM embedding has the highest cosine similarity
  with the test text: its poses); the grammar itself (each test talk composed again by the corpus's
  grammar with another random draw: the upper bound on this synthetic corpus).
Metrics as `learning.gesture.metrics` (FGD, FD, MAEJ [m]). The best generator's FGD is compared with every
other row's by a paired bootstrap over the test samples (the same 200 resamples for every row: the
difference's 95 % interval and a two-sided p); matched against shuffled text by that and per sample (MAEJ,
paired t / Wilcoxon). Writes metrics.json (one {"name", "fgd", "fd", "maej"} per row, the shuffled rows
included), statistics.json (the comparisons) and table.md.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from ari_twin.base.atomic import atomic_output
from ari_twin.base.jsonio import write_json
from ari_twin.learning.evaluation.statistics import paired_comparison
from ari_twin.learning.gesture.compose import Composer
from ari_twin.learning.gesture.metrics import (
    autoencoder_features,
    feature_distance,
    frechet_distance,
    joint_positions,
    maej,
)
from ari_twin.learning.gesture.mocap_units import MocapLibrary, load_bvhtools_library
from ari_twin.learning.gesture.samples import SAMPLE_POSES, SEED_POSES, Talk, cut_samples, load_talks
from ari_twin.learning.gesture.speakers import SpeakerStyle
from ari_twin.learning.gesture.train_autoencoder import load_autoencoder
from ari_twin.learning.gesture.train_gan import generate, load_generator
from ari_twin.learning.gesture.training_data import corpus_settings, denormalise, load_split

BOOTSTRAP = 200
GRAMMAR_DRAW = 7919  # the grammar baseline's seed offset: a draw the corpus never used


def _with_seed(real: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Unit directions (N, 34, 9, 3): the real samples' seed poses, then the last 30 of `directions`."""
    out = np.array(directions, float)
    out[:, :SEED_POSES] = real[:, :SEED_POSES]
    return out


def _row(
    name: str, real: np.ndarray, generated: np.ndarray, real_features: np.ndarray, autoencoder, mean: np.ndarray
) -> dict:
    """Metrics of generated unit directions (N, 34, 9, 3) against the real ones, with the FGD of each
    bootstrap resample of the test samples (the same resamples for every row, so rows can be paired)."""
    features = autoencoder_features(autoencoder, generated.reshape(len(generated), SAMPLE_POSES, 27) - mean)
    rng = np.random.default_rng(0)
    draws = np.array(
        [
            frechet_distance(real_features[i], features[i])
            for i in (rng.integers(0, len(real), len(real)) for _ in range(BOOTSTRAP))
        ]
    )
    per_sample = np.abs(joint_positions(real[:, SEED_POSES:]) - joint_positions(generated[:, SEED_POSES:])).mean(
        axis=(1, 2, 3)
    )
    return {
        "name": name,
        "fgd": frechet_distance(real_features, features),
        "fd": feature_distance(real_features, features),
        "maej": maej(real, generated),
        "_draws": draws,
        "_per_sample_maej": per_sample,
    }


def fgd_difference(a: dict, b: dict) -> dict:
    """FGD(a) - FGD(b) with its paired-bootstrap 95 % interval and two-sided p (share of resamples past 0)."""
    difference = a["_draws"] - b["_draws"]
    share = float(np.mean(difference >= 0))
    return {
        "difference": a["fgd"] - b["fgd"],
        "ci95": [float(np.percentile(difference, 2.5)), float(np.percentile(difference, 97.5))],
        "p": min(1.0, 2 * min(share, 1 - share) + 1 / len(difference)),
    }


def grammar_directions(corpus: Path, talks: list[Talk], stride: int, library: MocapLibrary) -> np.ndarray:
    """(N, 34, 9, 3) the test windows of the test talks composed again by the grammar (another draw)."""
    settings = corpus_settings(corpus)
    styles = [SpeakerStyle(**s) for s in settings["speakers"]]
    composer = Composer(library)
    seed = settings["config"]["seed"]
    again = []
    for k, talk in enumerate(talks):
        rng = np.random.default_rng(np.random.SeedSequence([seed, GRAMMAR_DRAW, k]))
        motion = composer.compose(talk.words, len(talk.directions), styles[talk.speaker], rng)
        again.append(Talk(talk.name, talk.speaker, motion.astype(np.float32), talk.words))
    samples = cut_samples(again, stride)
    return samples.poses().reshape(-1, SAMPLE_POSES, 9, 3).astype(float)


def _unit_rows(x: np.ndarray) -> np.ndarray:
    """Each row of (N, D) scaled to unit length."""
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def run(
    corpus: Path, autoencoder_path: Path, generators: dict[str, Path], library: MocapLibrary, out: Path
) -> list[dict]:
    """Compute every row, write metrics.json and table.md to `out`, return the rows."""
    torch.set_num_threads(2)
    started = time.perf_counter()
    autoencoder, _ = load_autoencoder(autoencoder_path)
    train = load_split(corpus, "train")
    mean = train.mean
    test = load_split(corpus, "test", mean)
    real = denormalise(test.poses, mean)
    real_features = autoencoder_features(autoencoder, real.reshape(len(real), SAMPLE_POSES, 27) - mean)
    rng = np.random.default_rng(0)
    rows: list[dict] = []
    shuffled_texts = rng.permutation(len(test))
    tests = {}
    for name, path in generators.items():
        generator, _, generator_mean = load_generator(path)
        matched = _with_seed(real, denormalise(generate(generator, test), generator_mean))
        shuffled = _with_seed(real, denormalise(generate(generator, test, texts_from=shuffled_texts), generator_mean))
        rows.append(_row(name, real, matched, real_features, autoencoder, mean))
        rows.append(_row(f"{name} (shuffled text)", real, shuffled, real_features, autoencoder, mean))
        tests[name] = {
            "maej_matched_minus_shuffled": paired_comparison(
                rows[-2]["_per_sample_maej"], rows[-1]["_per_sample_maej"]
            ),
            "fgd_matched_minus_shuffled": fgd_difference(rows[-2], rows[-1]),
        }
    still = np.broadcast_to(denormalise(np.zeros(27), mean), real.shape)
    rows.append(_row("mean pose", real, _with_seed(real, np.array(still)), real_features, autoencoder, mean))
    random_clip = denormalise(train.poses[rng.integers(0, len(train), len(test))], mean)
    rows.append(_row("random training clip", real, _with_seed(real, random_clip), real_features, autoencoder, mean))
    pooled_train = _unit_rows(train.features.pooled()[train.text_rows])
    pooled_test = _unit_rows(test.features.pooled()[test.text_rows])
    nearest = np.concatenate(
        [np.argmax(pooled_test[k : k + 512] @ pooled_train.T, axis=1) for k in range(0, len(test), 512)]
    )
    rows.append(
        _row(
            "nearest neighbour (sentence embedding)",
            real,
            _with_seed(real, denormalise(train.poses[nearest], mean)),
            real_features,
            autoencoder,
            mean,
        )
    )
    stride = corpus_settings(corpus)["config"]["stride"]
    grammar = grammar_directions(corpus, load_talks(corpus / "test.npz"), stride, library)
    rows.append(_row("grammar (upper bound)", real, _with_seed(real, grammar), real_features, autoencoder, mean))
    generated = [r for r in rows if r["name"] in generators]
    best = min(generated, key=lambda r: r["fgd"]) if generated else None
    comparisons = {r["name"]: fgd_difference(best, r) for r in rows if best is not None and r is not best}
    for row in rows:
        row.pop("_per_sample_maej")
        row.pop("_draws")
    write_json(out / "metrics.json", rows)
    statistics = {
        "best_generator": best["name"] if best else None,
        "fgd_best_minus_row": comparisons,
        "text_use": tests,
        "test_samples": len(test),
        "wall_s": round(time.perf_counter() - started, 1),
    }
    write_json(out / "statistics.json", statistics)
    lines = ["| method | FGD | best generator - row (95 % CI, p) | FD | MAEJ [m] |", "|---|---|---|---|---|"]
    for row in rows:
        c = comparisons.get(row["name"])
        paired = (
            f"{c['difference']:+.2f} ({c['ci95'][0]:+.2f} to {c['ci95'][1]:+.2f}, p {c['p']:.3f})" if c else "(best)"
        )
        lines.append(f"| {row['name']} | {row['fgd']:.3f} | {paired} | {row['fd']:.3f} | {row['maej']:.4f} |")
    with atomic_output(out / "table.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return rows


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--corpus", type=Path, required=True)
    parser.add_argument("--autoencoder", type=Path, required=True)
    parser.add_argument("--generators", nargs="+", default=[], metavar="NAME=CHECKPOINT")
    parser.add_argument("--mocap", type=Path, default=Path("build/bvhtools/bvhtools-1.6.0.tar.gz"))
    parser.add_argument("--out", type=Path, default=Path("results/gesture_generation"))
    args = parser.parse_args()
    generators = dict(item.split("=", 1) for item in args.generators)
    library = load_bvhtools_library(args.mocap)
    rows = run(args.corpus, args.autoencoder, {k: Path(v) for k, v in generators.items()}, library, args.out)
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
