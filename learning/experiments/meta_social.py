"""D6.5's meta-RL reward-family experiments on the twin: PEARL (parameter-matched) vs RBF-PEARL vs SAC-200.

Run: `python -m ari_twin.learning.experiments.meta_social [--config results/meta_social/config.json] [--experiments
gaze-convex,gaze-mlp,nav-convex] [--meta.iterations N --meta.seeds 0,1,2] [--out results/meta_social]`.
Experiments (D6.5 section 5.1.3): gaze control with convex and random-MLP reward families (latent d = 3,
k = 9 RBF units) and social navigation with convex families (d = 5, k = 5); meta-training tasks and
meta-test tasks are drawn from fixed seeds. Agents train in the fast fidelity; each final agent is
meta-tested again in the physics fidelity on the first `physics_test_tasks` test tasks (paired with the
fast result on the same tasks: the fidelity gap). Writes per experiment `results.json` (curves of
test-task return against meta-training environment steps, collapse diagnostic, SAC-200, gap),
`meta_test.png`, `collapse.png`, and the RBF-PEARL seed-0 policy `policy_rbf.pt` for `ari-twin run-policy`.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.geometry import wrap_angle
from ari_twin.learning.envs import ari_env_class, make_ari_env
from ari_twin.learning.envs.reward_families import sample_tasks
from ari_twin.learning.experiments import meta_rl
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.meta_rl import MetaConfig
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.experiments.tensorboard import run_writer

# name: (environment, reward family, latent d, RBF units k) from D6.5, and our reward scale: gaze
# returns are about 100 times the point robot's, for which PEARL's reward scale 5 was set.
EXPERIMENTS = {
    "gaze-convex": ("gaze", "convex", 3, 9, 1.0),
    "gaze-mlp": ("gaze", "mlp", 3, 9, 1.0),
    "nav-convex": ("social-nav", "convex", 5, 5, 5.0),
}
LABELS = {"matched": "PEARL (parameter-matched)", "rbf": "RBF-PEARL", "pearl": "PEARL"}
COLOURS = {"matched": "tab:blue", "rbf": "tab:orange", "pearl": "tab:green"}


@dataclass(frozen=True, kw_only=True)
class SocialMetaConfig:
    """Which experiments, how many tasks, the budget (MetaConfig), the baselines and the fidelity check."""

    experiments: tuple[str, ...] = tuple(EXPERIMENTS)
    """Which ARI experiments to run (names of EXPERIMENTS)."""
    meta: MetaConfig = field(
        default_factory=lambda: MetaConfig(
            iterations=50,
            gradient_steps=40,
            train_tasks=100,
            test_tasks=20,
            tasks_per_iteration=3,
            meta_batch=8,
            eval_every=10,
            replay_capacity=2000,
            conditionings=("matched", "rbf"),
            seeds=(0, 1, 2),
            workers=2,
        )
    )
    """The meta-training and meta-test budget."""
    sac_200_seeds: tuple[int, ...] = (0,)
    """Seeds of the SAC-200 baseline."""
    physics_test_tasks: int = 5
    """Meta-test tasks also run at physics fidelity (<= meta.test_tasks)."""

    def validate(self) -> None:
        """Raise ValueError on unknown experiments or task counts that do not fit."""
        unknown = [e for e in self.experiments if e not in EXPERIMENTS]
        if unknown:
            raise ValueError(f"unknown experiment(s) {unknown}; valid: {', '.join(EXPERIMENTS)}")
        if self.physics_test_tasks > self.meta.test_tasks:
            raise ValueError(f"physics_test_tasks {self.physics_test_tasks} > test_tasks {self.meta.test_tasks}")
        self.meta.validate()


def experiment_tasks(name: str, meta: MetaConfig) -> tuple[list, list]:
    """Meta-training and meta-test tasks of an experiment, each from its own fixed seed."""
    env_name, family = EXPERIMENTS[name][:2]
    components = len(ari_env_class(env_name).components)
    train = sample_tasks(family, np.random.default_rng(1000), components, meta.train_tasks)
    test = sample_tasks(family, np.random.default_rng(2000), components, meta.test_tasks)
    return train, test


def _meta(config: SocialMetaConfig, name: str) -> MetaConfig:
    _, _, latent, k, reward_scale = EXPERIMENTS[name]
    pearl = dataclasses.replace(config.meta.pearl, rbf_units=k, reward_scale=reward_scale)
    return dataclasses.replace(config.meta, latent=latent, pearl=pearl)


def _pearl_job(args: tuple[SocialMetaConfig, str, str, int, Path]) -> tuple[str, str, int, dict]:
    config, name, conditioning, seed, out = args
    env_name, family = EXPERIMENTS[name][:2]
    meta = _meta(config, name)
    train, test = experiment_tasks(name, meta)
    writer = run_writer(out / name, f"{conditioning}_seed{seed}")
    result = meta_rl.meta_train(meta, make_ari_env(env_name, family=family), train, test, conditioning, seed, writer)
    writer.close()
    agent = result.pop("agent")
    paired = test[: config.physics_test_tasks]
    gap = {}
    for fidelity in ("fast", "physics"):
        env = make_ari_env(env_name, family=family, fidelity=fidelity)
        gap[fidelity] = meta_rl.meta_test(agent, env, paired, meta, np.random.default_rng(seed + 11))["adapted_return"]
    result["fidelity_gap"] = gap
    if conditioning == "rbf" and seed == min(meta.seeds):
        agent.save_policy(out / name / "policy_rbf.pt", {"env": env_name, "family": family, "experiment": name})
    return name, conditioning, seed, result


def _sac_job(args: tuple[SocialMetaConfig, str, int]) -> tuple[str, str, int, dict]:
    config, name, seed = args
    env_name, family = EXPERIMENTS[name][:2]
    meta = _meta(config, name)
    returns = meta_rl.sac_200(meta, make_ari_env(env_name, family=family), experiment_tasks(name, meta)[1], seed)
    return name, "sac_200", seed, {"returns": returns, "mean_return": float(np.mean(returns))}


def _job(args: tuple) -> tuple[str, str, int, dict]:
    return _sac_job(args[1:]) if args[0] == "sac" else _pearl_job(args[1:])


def reference_returns(name: str, meta: MetaConfig, seed: int = 0) -> dict[str, float]:
    """Mean return over the test tasks of scripted references: ARI still, random actions, and for
    navigation a go-to-goal controller (turn toward the goal, drive at full speed when facing it)."""
    env_name, family = EXPERIMENTS[name][:2]
    env = make_ari_env(env_name, family=family)
    rng = np.random.default_rng(seed)

    def still(_: np.ndarray) -> np.ndarray:
        return np.zeros(2)

    def random(_: np.ndarray) -> np.ndarray:
        return rng.uniform(-1, 1, 2)

    def go_to_goal(_: np.ndarray) -> np.ndarray:
        x, y, yaw = env.twin.robot_pose()
        goal = env.goal  # type: ignore[attr-defined]  # only social-nav has one
        bearing = wrap_angle(np.arctan2(goal[1] - y, goal[0] - x) - yaw)
        return np.array([np.clip(2.0 * bearing, -1, 1), max(0.0, np.cos(bearing)) ** 4])

    policies = {"still": still, "random": random, **({"go_to_goal": go_to_goal} if env_name == "social-nav" else {})}
    tasks = experiment_tasks(name, meta)[1]
    returns = {}
    for label, policy in policies.items():
        env.reset(seed=seed)
        totals = []
        for task in tasks:
            env.set_task(task)
            obs, _ = env.reset()
            total, done = 0.0, False
            while not done:
                obs, reward, terminated, truncated, _ = env.step(policy(obs))
                total, done = total + float(reward), terminated or truncated
            totals.append(total)
        returns[label] = float(np.mean(totals))
    return returns


def summarise(runs: dict) -> dict:
    """Per method: final adapted return mean and std over seeds; SAC-200 mean; fidelity gap; collapse."""
    summary = {}
    for method, seeds in runs.items():
        if method == "sac_200":
            values = [r["mean_return"] for r in seeds.values()]
            summary[method] = {"return_mean": float(np.mean(values)), "return_std": float(np.std(values))}
            continue
        finals = [r["final"] for r in seeds.values()]
        fast = [r["fidelity_gap"]["fast"] for r in seeds.values()]
        physics = [r["fidelity_gap"]["physics"] for r in seeds.values()]
        summary[method] = {
            "return_mean": float(np.mean([f["adapted_return"] for f in finals])),
            "return_std": float(np.std([f["adapted_return"] for f in finals])),
            "prior_return_mean": float(np.mean([f["prior_return"] for f in finals])),
            "posterior_mean_spread": np.mean([f["posterior_mean_spread"] for f in finals], axis=0).tolist(),
            "kl_to_prior": np.mean([f["kl_to_prior"] for f in finals], axis=0).tolist(),
            "fast_return_on_paired_tasks": float(np.mean(fast)),
            "physics_return_on_paired_tasks": float(np.mean(physics)),
        }
    return summary


def main() -> None:
    """Command line: run every (experiment, method, seed) job in parallel processes; write results and plots."""
    parser = experiment_parser(__doc__, Path("results/meta_social"), SocialMetaConfig)
    parser.add_argument("--references-only", action="store_true", help="only the scripted reference returns")
    parser.add_argument("--replot", action="store_true", help="redraw the plots from the results.json files")
    args, config = parse_config(parser, SocialMetaConfig)
    if args.references_only or args.replot:
        for name in config.experiments:
            folder = args.out / name
            if args.references_only:
                with atomic_output(folder / "references.json") as tmp:
                    tmp.write_text(json.dumps(reference_returns(name, _meta(config, name)), indent=2))
            results = json.loads((folder / "results.json").read_text()) if args.replot else None
            if results is not None:
                plot_curves(name, results["runs"], _references(folder), folder / "meta_test.png")
                plot_collapse(name, results["summary"], folder / "collapse.png")
        return
    command = start_run(args.out, config)
    jobs: list[tuple] = [
        ("pearl", config, name, c, s, args.out)
        for name in config.experiments
        for c in config.meta.conditionings
        for s in config.meta.seeds
    ]
    jobs += [("sac", config, name, s) for name in config.experiments for s in config.sac_200_seeds]
    runs: dict = {name: {} for name in config.experiments}
    for name, method, seed, result in tqdm(
        run_jobs(_job, jobs, config.meta.workers, config.meta.ray_address), total=len(jobs), desc="jobs", unit="job"
    ):
        runs[name].setdefault(method, {})[seed] = result
    for name in config.experiments:
        folder = args.out / name
        folder.mkdir(parents=True, exist_ok=True)
        with atomic_output(folder / "references.json") as tmp:
            tmp.write_text(json.dumps(reference_returns(name, _meta(config, name)), indent=2))
        summary = summarise(runs[name])
        with atomic_output(folder / "results.json") as tmp:
            tmp.write_text(json.dumps({"summary": summary, "command": command, "runs": runs[name]}, indent=2))
        plot_curves(name, runs[name], _references(folder), folder / "meta_test.png")
        plot_collapse(name, summary, folder / "collapse.png")
        for method, values in summary.items():
            print(f"{name:12s} {method:8s} return {values['return_mean']:9.2f} +- {values['return_std']:.2f}")


def _references(folder: Path) -> dict[str, float]:
    path = folder / "references.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def plot_curves(name: str, runs: dict, references: dict[str, float], path: Path) -> None:
    """Test-task return (after 200 exploration steps) against meta-training steps: mean and std over seeds,
    SAC-200 and the scripted references as horizontal lines."""
    fig, ax = new_axes(7, 4)
    for (label, value), colour in zip(references.items(), ("0.4", "0.65", "tab:purple")):
        ax.axhline(value, color=colour, ls=":", label=f"{label.replace('_', ' ')} ({value:.1f})")
    for method, seeds in runs.items():
        if method == "sac_200":
            value = np.mean([r["mean_return"] for r in seeds.values()])
            ax.axhline(value, color="tab:red", ls="--", label=f"SAC-200 ({value:.1f})")
            continue
        steps = np.array([[step for _, step, _ in r["curve"]] for r in seeds.values()]).mean(axis=0)
        returns = np.array([[m["adapted_return"] for _, _, m in r["curve"]] for r in seeds.values()])
        mean, std = returns.mean(axis=0), returns.std(axis=0)
        ax.plot(steps, mean, color=COLOURS[method], label=f"{LABELS[method]} ({len(seeds)} seeds)")
        ax.fill_between(steps, mean - std, mean + std, color=COLOURS[method], alpha=0.2)
    ax.set_xlabel("meta-training environment steps")
    ax.set_ylabel("meta-test return (held-out tasks)")
    ax.set_title(f"{name}: return after 200 exploration steps")
    ax.legend(fontsize=8)
    save_figure(fig, path)


def plot_collapse(name: str, summary: dict, path: Path) -> None:
    """Per latent dimension: spread of posterior means across test tasks, and KL to the prior."""
    fig, axes = new_axes(8, 3.2, columns=2)
    methods = [m for m in summary if m != "sac_200"]
    for k, method in enumerate(methods):
        for ax, key in zip(axes, ("posterior_mean_spread", "kl_to_prior")):
            values = summary[method][key]
            x = np.arange(len(values)) + (k - (len(methods) - 1) / 2) * 0.35
            ax.bar(x, values, width=0.35, color=COLOURS[method], label=LABELS[method])
    axes[0].set_title("spread of posterior means across tasks")
    axes[1].set_title("KL(posterior || prior)")
    for ax in axes:
        ax.set_xlabel("latent dimension")
        ax.legend(fontsize=7)
    fig.suptitle(f"{name}: posterior-collapse diagnostic (final agents, mean over seeds)")
    save_figure(fig, path)


if __name__ == "__main__":
    main()
