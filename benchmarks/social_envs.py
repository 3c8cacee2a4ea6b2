"""Speed of the social environments: env steps/s of AriGaze-v0 and AriSocialNav-v0 in both fidelities,
one process, and in the fast fidelity also two independent processes at once (one per core, as the
experiments run their jobs), summed; and AriGaze-v0 with observation="perceived" (the head camera rendered
and the perception network run at every step, 2 torch threads). Random actions, episodes reset as they end.
Run: `.venv/bin/python -m benchmarks.social_envs`.
Targets: 2,000 steps/s for gaze and 1,000 for social navigation, fast, on this 2-core CPU.
"""

from __future__ import annotations

import multiprocessing
import statistics
import time

import numpy as np

from ari_twin.learning.envs import make_ari_env

STEPS = {"fast": 2000, "physics": 200, "perceived": 60}
ENVS = ("gaze", "social-nav")


def single_process(name: str, fidelity: str) -> float:
    """Median steps/s over 3 repeats of STEPS[fidelity] steps ("perceived": gaze at physics, perceived)."""
    options = {"fidelity": "physics", "observation": "perceived"} if fidelity == "perceived" else {"fidelity": fidelity}
    env = make_ari_env(name, **options)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    rates = []
    for _ in range(3):
        actions = rng.uniform(-1, 1, (STEPS[fidelity], 2))
        start = time.perf_counter()
        for action in actions:
            *_, truncated, _ = env.step(action)
            if truncated:
                env.reset()
        rates.append(len(actions) / (time.perf_counter() - start))
    return statistics.median(rates)


def _fast_rate(name: str) -> float:
    return single_process(name, "fast")


def two_processes(name: str) -> float:
    """Total steps/s of two fast environments stepping at the same time in two worker processes."""
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        return float(sum(pool.map(_fast_rate, [name, name])))


def main() -> None:
    """Print one line per measurement."""
    for name in ENVS:
        for fidelity in ("fast", "physics"):
            print(f"{name:10s} {fidelity:7s} 1 process   {single_process(name, fidelity):8.0f} steps/s")
        print(f"{name:10s} fast    2 processes {two_processes(name):8.0f} steps/s (total)")
    print(f"{'gaze':10s} physics, perceived {single_process('gaze', 'perceived'):8.1f} steps/s")


if __name__ == "__main__":
    main()
