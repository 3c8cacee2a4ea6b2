"""Speed of the social environments: env steps/s of AriGaze-v0 and AriSocialNav-v0 in both fidelities,
one process, and in the fast fidelity also two processes (gymnasium's AsyncVectorEnv, one per core).
Random actions, episodes reset as they end. Run: `.venv/bin/python -m benchmarks.social_envs`.
Targets (issue 6): 2,000 steps/s for gaze and 1,000 for social navigation, fast, on this 2-core CPU.
"""

from __future__ import annotations

import statistics
import time

import gymnasium as gym
import numpy as np

import learning.envs  # noqa: F401  (registers the ids)
from learning.envs import make_ari_env

STEPS = {"fast": 2000, "physics": 200}
ENVS = {"gaze": "AriGaze-v0", "social-nav": "AriSocialNav-v0"}


def single_process(name: str, fidelity: str) -> float:
    """Median steps/s over 3 repeats of STEPS[fidelity] steps."""
    env = make_ari_env(name, fidelity=fidelity)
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


def two_processes(name: str) -> float:
    """Total steps/s of two fast environments stepping in parallel worker processes."""
    vector = gym.vector.AsyncVectorEnv([lambda: gym.make(ENVS[name])] * 2, context="spawn")
    vector.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):  # warm up the workers
        vector.step(rng.uniform(-1, 1, (2, 2)))
    steps = STEPS["fast"] // 2
    start = time.perf_counter()
    for _ in range(steps):
        vector.step(rng.uniform(-1, 1, (2, 2)))
    rate = 2 * steps / (time.perf_counter() - start)
    vector.close()
    return rate


def main() -> None:
    """Print one line per measurement."""
    for name in ENVS:
        for fidelity in ("fast", "physics"):
            print(f"{name:10s} {fidelity:7s} 1 process   {single_process(name, fidelity):8.0f} steps/s")
        print(f"{name:10s} fast    2 processes {two_processes(name):8.0f} steps/s (total)")


if __name__ == "__main__":
    main()
