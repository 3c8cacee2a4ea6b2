"""`nav-bench`'s speed: 500 circle-crossing episodes with 5 people (CrowdNav's test set size) per peer policy and
for the committed learned policy, bare and behind the safety shield, on ARI's base at the fast fidelity, in one
process (issue target: <= 10 minutes on 2 cores).

Run: `.venv/bin/python -m benchmarks.nav_bench [EPISODES] [POLICY ...]` (POLICY: a peer, sac or sac+shield;
default all).
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import sys
import time

from ari_twin.learning.experiments.social_nav_bench import LEARNED, make_policy
from ari_twin.learning.navigation.bench import BenchSetting, bench
from ari_twin.learning.navigation.peers import PEERS


def main() -> None:
    """Time each policy over the episodes; print episodes/s and the wall time of the whole set."""
    arguments = sys.argv[1:] if __name__ == "__main__" else []
    episodes = int(arguments[0]) if arguments else 500
    names = arguments[1:] or [*PEERS, *LEARNED]
    setting = BenchSetting(scenario="circle-crossing", humans=5, episodes=episodes, seed=0)
    for name in names:
        start = time.perf_counter()
        result = bench(name, make_policy(name), setting)
        seconds = time.perf_counter() - start
        steps = sum(round(m["duration_s"] / 0.25) for m in result["per_episode"])
        print(
            f"{name:<13s} {episodes} episodes in {seconds:6.1f} s ({episodes / seconds:5.1f} episodes/s, "
            f"{steps / seconds:6.0f} steps/s), success {result['success_rate']:.3f}"
        )


if __name__ == "__main__":
    main()
