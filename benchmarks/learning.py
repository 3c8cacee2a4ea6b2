"""Learning-core speed: SAC updates/s (ours against Stable-Baselines3, same sizes), PEARL meta-update
time, SFR-QL updates/s, environment steps/s. Single torch thread. Run: `.venv/bin/python -m benchmarks.learning`.
"""

from __future__ import annotations

import statistics
import time

import gymnasium as gym
import numpy as np
import torch

from ari_twin.learning.envs.racer import RacerEnv, RacerTask
from ari_twin.learning.rl.pearl import PEARL, PEARLConfig
from ari_twin.learning.rl.replay import random_transitions
from ari_twin.learning.rl.sac import SAC, SACConfig
from ari_twin.learning.rl.successor import SFRQLAgent, TransferConfig

UPDATES = 300


def median_rate(run, count: int, repeats: int = 3) -> float:
    """Median of count / seconds over repeats."""
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        rates.append(count / (time.perf_counter() - start))
    return statistics.median(rates)


def sac_ours() -> float:
    agent = SAC(3, 1, SACConfig(), seed=0)
    batch = random_transitions(np.random.default_rng(0), 3, 1, 256)
    return median_rate(lambda: [agent.update(batch) for _ in range(UPDATES)], UPDATES)


def sac_sb3() -> float | None:
    try:
        from stable_baselines3 import SAC as SB3SAC
    except ImportError:
        return None
    model = SB3SAC(
        "MlpPolicy",
        gym.make("Pendulum-v1"),
        batch_size=256,
        learning_starts=0,
        policy_kwargs={"net_arch": [256, 256]},
        device="cpu",
        seed=0,
        verbose=0,
    )
    model.learn(total_timesteps=300)  # fills the buffer
    return median_rate(lambda: model.train(gradient_steps=UPDATES, batch_size=256), UPDATES)


def pearl_update_ms() -> float:
    agent = PEARL(2, 2, PEARLConfig(conditioning="rbf"), seed=0)
    rng = np.random.default_rng(0)
    context = torch.as_tensor(rng.normal(size=(10, 64, 7)).astype(np.float32))
    batch = {k: torch.as_tensor(v) for k, v in random_transitions(rng, 2, 2, 64, tasks=10).items()}
    return 1e3 / median_rate(lambda: [agent.update(context, batch) for _ in range(20)], 20)


def sfr_updates() -> float:
    agent = SFRQLAgent(120, 3, 3, TransferConfig(), seed=0)
    agent.start_task(RacerTask.sample(np.random.default_rng(0)))
    env = RacerEnv(agent.task)
    state, _ = env.reset(seed=0)
    for _ in range(200):
        next_state, reward, _, _, info = env.step(0)
        agent.buffer.add(s=state, a=0, phi=info["features"], r=reward, s2=next_state)
        state = next_state

    def run() -> None:
        for _ in range(UPDATES):
            agent.observe(state, 0, 0.0, state, info["features"])

    return median_rate(run, UPDATES)


def racer_steps() -> float:
    env = RacerEnv()
    env.reset(seed=0)
    return median_rate(lambda: [env.step(k % 3) for k in range(5000)], 5000)


def main() -> None:
    """Print the Markdown rows."""
    torch.set_num_threads(1)
    ours, sb3 = sac_ours(), sac_sb3()
    print("| measurement | result | target |")
    print("|---|---|---|")
    ratio = f" ({ours / sb3:.2f}x SB3)" if sb3 else ""
    print(f"| SAC gradient updates, 2 x 256, batch 256 | {ours:.0f} /s{ratio} | >= 1.5x SB3 |")
    if sb3:
        print(f"| Stable-Baselines3 SAC, same sizes | {sb3:.0f} /s | |")
    print(f"| PEARL meta-update (RBF, 10 tasks x 64, 3 x 300) | {pearl_update_ms():.1f} ms | |")
    print(f"| SFR-QL environment step + update (batch 32) | {sfr_updates():.0f} /s | |")
    print(f"| racer environment steps | {racer_steps():.0f} /s | |")


if __name__ == "__main__":
    main()
