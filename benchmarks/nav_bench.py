"""`nav-bench`'s speed: 500 circle-crossing episodes with 5 people (CrowdNav's test set size) per peer policy,
on ARI's base at the fast fidelity, in one process (issue target: <= 10 minutes on 2 cores).

Run: `.venv/bin/python -m benchmarks.nav_bench [EPISODES]`.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import sys
import time

from ari_twin.learning.navigation.bench import BenchSetting, bench
from ari_twin.learning.navigation.peers import PEERS, make_peer


def main() -> None:
    """Time each peer over the episodes; print episodes/s and the wall time of the whole set."""
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 and __name__ == "__main__" else 500
    setting = BenchSetting(scenario="circle-crossing", humans=5, episodes=episodes, seed=0)
    for name in PEERS:
        start = time.perf_counter()
        result = bench(name, make_peer(name), setting)
        seconds = time.perf_counter() - start
        steps = sum(round(m["duration_s"] / 0.25) for m in result["per_episode"])
        print(
            f"{name:<13s} {episodes} episodes in {seconds:6.1f} s ({episodes / seconds:5.1f} episodes/s, "
            f"{steps / seconds:6.0f} steps/s), success {result['success_rate']:.3f}"
        )


if __name__ == "__main__":
    main()
