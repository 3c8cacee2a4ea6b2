"""PEARL and RBF-PEARL: the posterior product, the RBF layer, the conditioning sizes, a meta-training smoke test."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from ari_twin.learning.envs.point_robot import PointRobotEnv
from ari_twin.learning.experiments.pearl_point_robot import MetaConfig, meta_train
from ari_twin.learning.rl.pearl import PEARL, ContextEncoder, PEARLConfig, RBFLayer, task_conditioning
from ari_twin.learning.rl.replay import random_transitions

SMALL = {"encoder_hidden": (16, 16, 16), "hidden": (16, 16, 16)}
FEW_TASKS = {
    "train_tasks": 4,
    "test_tasks": 2,
    "tasks_per_iteration": 2,
    "meta_batch": 2,
    "context_size": 8,
    "batch_size": 8,
}


def test_posterior_is_the_product_of_gaussian_factors():
    encoder = ContextEncoder(7, 3, (8,))
    context = torch.rand(5, 7)
    mean, variance = encoder(context)
    mu, raw = encoder.net(context).split(3, dim=-1)
    factor_variance = torch.nn.functional.softplus(raw)
    expected_variance = 1 / (1 / factor_variance).sum(0)
    torch.testing.assert_close(variance, expected_variance)
    torch.testing.assert_close(mean, expected_variance * (mu / factor_variance).sum(0))
    assert torch.all(variance <= factor_variance.min(0).values + 1e-6)  # more evidence, less uncertainty


def test_rbf_layer_values_and_shape():
    layer = RBFLayer(latent=2, units=9)
    z = torch.tensor([[0.0, 2.0]])
    out = layer(z)
    assert out.shape == (1, 18)
    assert out[0, 4].item() == pytest.approx(1.0)  # z_0 = 0 sits on the middle centre
    assert out[0, 9 + 8].item() == pytest.approx(1.0)  # z_1 = 2 on the last centre
    spacing = 0.5
    assert out[0, 5].item() == pytest.approx(np.exp(-1.0 / spacing**2 * spacing**2))  # one spacing away: e^-1
    fixed = RBFLayer(2, 9, trainable=False)
    assert not any(p.requires_grad for p in fixed.parameters())


@pytest.mark.parametrize(("conditioning", "size"), [("pearl", 5), ("rbf", 45), ("matched", 45)])
def test_task_conditioning_sizes(conditioning, size):
    module, out = task_conditioning(PEARLConfig(conditioning=conditioning), torch.Generator().manual_seed(0))
    assert out == size and module(torch.zeros(3, 5)).shape == (3, size)


def _meta_batch(rng: np.random.Generator, tasks: int, size: int) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """A synthetic context (tasks, 2 size, 7) and batch (tasks, size, ...) for a 2-D observation, 2-D action agent."""
    context = torch.as_tensor(rng.normal(size=(tasks, 2 * size, 7)).astype(np.float32))
    return context, {k: torch.as_tensor(v) for k, v in random_transitions(rng, 2, 2, size, tasks).items()}


def test_updates_fit_the_critic_and_train_the_encoder():
    # discount 0: the critic's targets are the (scaled) rewards of the fixed batch, which it must come to fit
    agent = PEARL(2, 2, PEARLConfig(conditioning="rbf", discount=0.0, learning_rate=3e-3, **SMALL), seed=0)
    before = [p.clone() for p in agent.encoder.parameters()]
    context, batch = _meta_batch(np.random.default_rng(0), 4, 8)
    first = agent.update(context, batch)
    for _ in range(300):
        last = agent.update(context, batch)
    assert last["critic_loss"] < 0.5 * first["critic_loss"]
    assert min(first["kl"], last["kl"]) >= 0
    assert any(not torch.equal(a, b) for a, b in zip(before, agent.encoder.parameters()))


def test_the_anchor_pulls_the_actions_toward_zero():
    context, batch = _meta_batch(np.random.default_rng(1), 4, 16)
    obs = torch.as_tensor(np.random.default_rng(2).normal(size=(32, 2)).astype(np.float32))
    sizes = []
    for weight in (0.0, 5.0):
        agent = PEARL(2, 2, PEARLConfig(learning_rate=3e-3, anchor_weight=weight, **SMALL), seed=0)
        for _ in range(100):
            agent.update(context, batch)
        sizes.append(np.mean([np.abs(agent.act(o.numpy(), np.zeros(5), deterministic=True)).sum() for o in obs]))
    assert sizes[1] < 0.5 * sizes[0]  # same seed, same data: only the anchor differs


def test_a_fixed_temperature_stays_fixed_and_a_learned_one_moves():
    context, batch = _meta_batch(np.random.default_rng(3), 4, 8)
    alphas = {}
    for fixed in (None, 0.2):
        agent = PEARL(2, 2, PEARLConfig(learning_rate=3e-3, fixed_alpha=fixed, **SMALL), seed=0)
        for _ in range(20):
            agent.update(context, batch)
        alphas[fixed] = agent.alpha
    assert alphas[0.2] == pytest.approx(0.2, rel=1e-6)
    assert abs(alphas[None] - 1.0) > 1e-3  # the learned temperature starts at 1 and takes Adam steps


def test_bad_configs_fail():
    with pytest.raises(ValueError, match="fixed_alpha"):
        PEARLConfig(fixed_alpha=0.0).validate()
    with pytest.raises(ValueError, match="anchor_weight"):
        PEARLConfig(anchor_weight=-1.0).validate()
    with pytest.raises(ValueError, match="rbf_units"):
        PEARLConfig(rbf_units=0).validate()
    with pytest.raises(ValueError, match="unknown conditioning"):
        PEARLConfig(conditioning="film").validate()  # type: ignore[arg-type]


def test_point_robot_rewards_and_limits():
    env = PointRobotEnv(goal_angle=0.0)
    env.reset(seed=0)
    obs, reward, _, truncated, _ = env.step(np.array([5.0, 0.0]))  # clipped to 0.1
    np.testing.assert_allclose(obs, [0.1, 0.0])
    assert reward == pytest.approx(-0.9) and not truncated
    with pytest.raises(ValueError, match="goal angle"):
        env.set_task(4.0)


def test_meta_training_smoke():
    config = MetaConfig(iterations=2, gradient_steps=2, exploration_steps=40, pearl=PEARLConfig(**SMALL), **FEW_TASKS)
    result = meta_train(config, "pearl", seed=0)
    final = result["final"]
    assert set(final) == {
        "adapted_return",
        "prior_return",
        "adapted",
        "prior",
        "posterior_means",
        "posterior_mean_spread",
        "kl_to_prior",
        "updates",
    }
    assert np.shape(final["adapted"]) == np.shape(final["prior"]) == (2, config.evaluation_worlds)
    assert np.shape(final["posterior_means"]) == (2, config.latent) and final["updates"] == 4
    assert len(final["posterior_mean_spread"]) == len(final["kl_to_prior"]) == config.latent
    assert min(final["kl_to_prior"]) >= 0.0


def test_validation_keeps_the_best_point_and_leaves_training_alone():
    from ari_twin.learning.experiments import meta_rl

    config = MetaConfig(
        iterations=4,
        gradient_steps=3,
        exploration_steps=20,
        eval_every=1,
        evaluation_worlds=2,
        pearl=PEARLConfig(**SMALL, learning_rate=3e-2),  # large steps: the points differ
        **FEW_TASKS,
    )
    train, test, validation = [0.2, 1.0, 1.8, 2.6], [0.6, 2.2], [0.4, 1.4, 2.9]
    plain = meta_rl.meta_train(config, PointRobotEnv(), train, test, "rbf", seed=0)
    kept = meta_rl.meta_train(config, PointRobotEnv(), train, test, "rbf", seed=0, validation_tasks=validation)
    # the same training run: every curve point's test metrics and the last agent are unchanged by validation
    for (_, _, a), (_, _, b) in zip(plain["curve"], kept["curve"]):
        assert a["adapted"] == b["adapted"] and a["updates"] == b["updates"]
    assert kept["final_last"]["adapted"] == plain["final"]["adapted"]
    assert "validation_return" not in plain["curve"][0][2]
    scores = {m["updates"]: m["validation_return"] for _, _, m in kept["curve"]}
    best = max(scores, key=lambda u: scores[u])
    assert kept["final"]["updates"] == kept["agent"].updates == best
    again = meta_rl.meta_test(kept["agent"], PointRobotEnv(), test, config, seed=0, worlds=2)
    assert again["adapted"] == kept["final"]["adapted"]  # "final" scores the agent that was kept
    with pytest.raises(ValueError, match="validation_tasks"):
        MetaConfig(validation_tasks=-1).validate()


def test_sac_200_baseline_smoke():
    from ari_twin.learning.experiments.pearl_point_robot import sac_200

    config = MetaConfig(
        test_tasks=1, exploration_steps=40, batch_size=8, sac_200_updates_per_observation=1, pearl=PEARLConfig(**SMALL)
    )
    assert np.isfinite(sac_200(config, seed=0))


def test_pearl_checkpoint_round_trip_and_mismatch(tmp_path):
    from ari_twin.base.checkpoint import CheckpointError

    agent = PEARL(2, 2, PEARLConfig(conditioning="rbf", **SMALL), seed=0)
    context, batch = _meta_batch(np.random.default_rng(1), 2, 4)
    agent.update(context, batch)
    path = agent.save(tmp_path / "pearl.pt")
    restored = PEARL(2, 2, PEARLConfig(conditioning="rbf", **SMALL), seed=5)
    restored.load(path)
    z = np.zeros(5, np.float32)
    np.testing.assert_allclose(restored.act(np.ones(2), z, True), agent.act(np.ones(2), z, True))
    np.testing.assert_allclose(restored.posterior(context[0].numpy())[0], agent.posterior(context[0].numpy())[0])
    with pytest.raises(CheckpointError, match="PEARL/pearl"):
        PEARL(2, 2, PEARLConfig(conditioning="pearl", **SMALL)).load(path)


def test_meta_tests_leave_the_training_worlds_alone():
    from ari_twin.learning.envs.gaze import AriGazeEnv
    from ari_twin.learning.experiments import meta_rl

    config = MetaConfig(test_tasks=1, exploration_steps=5, pearl=PEARLConfig(**SMALL))
    env = AriGazeEnv()
    env.reset(seed=11)
    agent = PEARL(int(np.prod(env.observation_space.shape)), 2, dataclasses.replace(config.pearl, latent=config.latent))
    before = env.np_random.bit_generator.state
    first = meta_rl.meta_test(agent, env, [env.task], config, seed=0, worlds=2)
    assert env.np_random.bit_generator.state == before  # training resets draw the worlds they would have drawn
    again = meta_rl.meta_test(agent, AriGazeEnv(), [env.task], config, seed=0, worlds=2)
    assert first["adapted"] == again["adapted"] and first["prior"] == again["prior"]  # common worlds


def test_oracle_sees_the_task_and_is_scored_on_common_worlds():
    from ari_twin.learning.envs.point_robot import PointRobotEnv
    from ari_twin.learning.experiments import meta_rl

    config = MetaConfig(
        iterations=2,
        gradient_steps=2,
        train_tasks=3,
        test_tasks=2,
        tasks_per_iteration=1,
        batch_size=4,
        meta_batch=2,
        eval_every=1,
        evaluation_worlds=3,
        pearl=PEARLConfig(**SMALL),
    )
    seen = []

    def describe(angle: float) -> np.ndarray:
        seen.append(angle)
        return np.array([np.cos(angle), np.sin(angle)])

    result = meta_rl.oracle_train(config, PointRobotEnv(), [0.1, 1.0, 2.0], [0.5, 2.5], describe, seed=0)
    assert {0.1, 1.0, 2.0, 0.5, 2.5} <= set(seen)
    assert np.shape(result["final"]["returns"]) == (2, 3) and result["final"]["updates"] == 4
    assert [entry[0] for entry in result["curve"]] == [1, 2]


def test_the_references_sac_trains_as_pearl_is_configured():
    from ari_twin.learning.experiments import meta_rl
    from ari_twin.learning.rl.sac import SAC

    pearl = PEARLConfig(learning_rate=1e-4, discount=0.9, polyak=0.01, fixed_alpha=0.5, **SMALL)
    sac = meta_rl.reference_sac(pearl, 32)
    settings = (sac.hidden, sac.batch_size, sac.learning_rate, sac.discount, sac.polyak)
    assert settings == ((16, 16, 16), 32, 1e-4, 0.9, 0.01)
    agent = SAC(2, 2, sac, seed=0)
    agent.update(random_transitions(np.random.default_rng(0), 2, 2, 8))
    assert agent.alpha == pytest.approx(0.5, rel=1e-6)  # held, as PEARL holds it
    assert meta_rl.reference_sac(PEARLConfig(), 8).fixed_alpha is None  # learned, as PEARL learns it


@pytest.mark.parametrize("encoder", ["factors", "regression"])
def test_reward_features_join_the_context_and_explain_its_reward(tmp_path, encoder):
    from ari_twin.learning.envs.reward_families import ConvexTask
    from ari_twin.learning.experiments import meta_rl
    from ari_twin.learning.experiments.families import FAMILIES
    from ari_twin.learning.experiments.rollouts import infer_task, rollout

    env = FAMILIES["nav-convex-residual"].make_env(episode_steps=6)
    config = MetaConfig(iterations=1, gradient_steps=1, exploration_steps=6, reward_features=True, **FEW_TASKS)
    config = dataclasses.replace(config, pearl=PEARLConfig(encoder=encoder, reward_decoder_weight=1.0, **SMALL))
    tasks = [ConvexTask(tuple(w)) for w in np.random.default_rng(0).dirichlet(np.ones(5), 6)]
    agent = meta_rl.meta_train(config, env, tasks[:4], tasks[4:], "rbf", seed=0)["agent"]
    size = int(np.prod(env.observation_space.shape))
    assert agent.config.context_features == 5 and agent.context_width == 2 * size + 2 + 1 + 5
    assert agent.reward_decoder is not None and agent.updates == 1
    env.set_task(tasks[0])
    rows = np.array([step[-1] for step in rollout(agent, env, np.zeros(5, np.float32))])
    reward, features = rows[:, size + 2], rows[:, -5:]  # a row is (s, a, r, s', features)
    np.testing.assert_allclose(reward, features @ np.array(tasks[0].weights), rtol=1e-5, atol=1e-5)
    mean, _ = infer_task(agent, env, 6, np.random.default_rng(1))
    restored, _ = PEARL.from_policy(agent.save_policy(tmp_path / "policy.pt"))
    assert restored.config.context_features == 5 and restored.config.encoder == encoder
    np.testing.assert_allclose(restored.posterior(rows)[0], agent.posterior(rows)[0])
    assert mean.shape == (5,) and np.isfinite(mean).all()


def test_reward_features_need_an_env_that_reports_them():
    from ari_twin.learning.experiments import meta_rl
    from ari_twin.learning.experiments.rollouts import step_features

    config = MetaConfig(iterations=1, gradient_steps=1, reward_features=True, pearl=PEARLConfig(**SMALL), **FEW_TASKS)
    with pytest.raises(ValueError, match="names no reward components"):
        meta_rl.meta_train(config, PointRobotEnv(), [0.2, 1.0, 1.8, 2.6], [0.6, 2.2], "rbf", seed=0)
    with pytest.raises(ValueError, match="context_features 3"):
        step_features({"reward_components": {"a": 1.0, "b": 2.0}}, 3)
    assert step_features({}, 0).shape == (0,)
    with pytest.raises(ValueError, match="context_features"):
        PEARLConfig(context_features=-1).validate()


def test_the_reward_decoder_makes_z_tell_the_tasks_apart(tmp_path):
    # two tasks whose rewards weigh two features oppositely: a decoder that ignores z cannot do better than
    # predicting their average, a mean squared error of 0.5 on unit-normal features
    rng = np.random.default_rng(0)
    features = rng.normal(size=(2, 32, 2)).astype(np.float32)
    rewards = np.stack([features[0, :, 0], features[1, :, 1]])  # task 0: w (1, 0); task 1: w (0, 1)
    obs, action = rng.normal(size=(2, 32, 2)), rng.normal(size=(2, 32, 2))
    rows = np.concatenate([obs, action, rewards[..., None], obs, features], -1).astype(np.float32)
    context = torch.as_tensor(rows)
    _, batch = _meta_batch(rng, 2, 8)
    config = PEARLConfig(learning_rate=3e-3, context_features=2, reward_decoder_weight=1.0, **SMALL)
    agent = PEARL(2, 2, config, seed=0)
    first = agent.update(context, batch)["reward_prediction_loss"]
    for _ in range(400):
        last = agent.update(context, batch)["reward_prediction_loss"]
    assert first > 0.3 and last < 0.1
    means = [agent.posterior(rows[t])[0] for t in range(2)]
    assert np.linalg.norm(means[0] - means[1]) > 0.5
    restored = PEARL(2, 2, config, seed=3)
    restored.load(agent.save(tmp_path / "decoder.pt"))  # the decoder travels with a full checkpoint
    for a, b in zip(agent.reward_decoder.parameters(), restored.reward_decoder.parameters()):
        torch.testing.assert_close(a, b)
    with pytest.raises(ValueError, match="needs context_features"):
        PEARLConfig(reward_decoder_weight=1.0).validate()
    with pytest.raises(ValueError, match="reward_decoder_weight"):
        PEARLConfig(context_features=2, reward_decoder_weight=-1.0).validate()


def test_meta_configs_check_the_decoder_before_training():
    with pytest.raises(ValueError, match="need reward_features"):
        MetaConfig(pearl=PEARLConfig(reward_decoder_weight=1.0)).validate()
    MetaConfig(reward_features=True, pearl=PEARLConfig(reward_decoder_weight=1.0)).validate()


def _linear_reward_rows(rng: np.random.Generator, weights: np.ndarray, rows: int) -> np.ndarray:
    """Context rows (tasks, rows, 2 + 2 + 1 + 2 + F) of a 2-D observation, 2-D action agent whose rewards are
    r = w . phi for each task's weights (tasks, F) and unit-normal features phi."""
    tasks, count = weights.shape
    features = rng.normal(size=(tasks, rows, count))
    obs, action = rng.normal(size=(tasks, rows, 2)), rng.normal(size=(tasks, rows, 2))
    reward = features @ weights[..., None]
    return np.concatenate([obs, action, reward, obs, features], -1).astype(np.float32)


def test_the_regression_encoder_reads_the_task_weights_from_the_context(tmp_path):
    rng = np.random.default_rng(0)
    weights = rng.dirichlet(np.ones(5), 4)
    rows = _linear_reward_rows(rng, weights, 40)
    config = PEARLConfig(encoder="regression", context_features=5, **SMALL)
    agent = PEARL(2, 2, config, seed=0)
    estimated = agent.encoder.task_weights(torch.as_tensor(rows)).numpy()
    np.testing.assert_allclose(estimated, weights, atol=5e-3)  # the ridge biases them by ~1e-3
    silent = rows.copy()
    silent[..., -1] = 0.0  # a component that never fires: its weight reads 0, the others stay exact
    silent[..., 4] = (silent[..., -5:-1] @ weights[:, :4, None])[..., 0]
    estimated = agent.encoder.task_weights(torch.as_tensor(silent)).numpy()
    np.testing.assert_allclose(estimated[:, :4], weights[:, :4], atol=5e-3)
    np.testing.assert_allclose(estimated[:, 4], 0.0, atol=1e-6)
    mean, variance = agent.posterior(rows[0])
    np.testing.assert_allclose(agent.posterior(rows[0][::-1].copy())[0], mean, rtol=1e-5, atol=1e-6)
    assert mean.shape == variance.shape == (5,) and (variance > 0).all()
    restored, _ = PEARL.from_policy(agent.save_policy(tmp_path / "policy.pt"))
    assert restored.config.encoder == "regression"
    np.testing.assert_allclose(restored.posterior(rows[1])[0], agent.posterior(rows[1])[0])


def test_the_regression_encoder_learns_through_the_critic_and_decoder():
    rng = np.random.default_rng(1)
    rows = torch.as_tensor(_linear_reward_rows(rng, np.eye(2), 32))  # two tasks, one feature each
    _, batch = _meta_batch(rng, 2, 8)
    config = PEARLConfig(encoder="regression", context_features=2, reward_decoder_weight=1.0, **SMALL)
    agent = PEARL(2, 2, dataclasses.replace(config, learning_rate=3e-3), seed=0)
    before = [p.detach().clone() for p in agent.encoder.parameters()]
    first = agent.update(rows, batch)["reward_prediction_loss"]
    for _ in range(300):
        last = agent.update(rows, batch)["reward_prediction_loss"]
    assert all(not torch.equal(a, b) for a, b in zip(before, agent.encoder.parameters()))
    assert first > 0.3 and last < 0.1  # z-blind, the decoder's floor is 0.5


def test_the_regression_encoder_needs_features():
    with pytest.raises(ValueError, match="encoder 'regression' needs context_features"):
        PEARLConfig(encoder="regression").validate()
    with pytest.raises(ValueError, match="unknown encoder 'mean'"):
        PEARLConfig(encoder="mean").validate()  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="need reward_features"):
        MetaConfig(pearl=PEARLConfig(encoder="regression")).validate()
    MetaConfig(reward_features=True, pearl=PEARLConfig(encoder="regression")).validate()


def _value_agent(**overrides) -> PEARL:
    """A small PEARL with PEARL's V network."""
    return PEARL(2, 2, PEARLConfig(value_network=True, learning_rate=3e-3, **SMALL, **overrides), seed=0)


def test_with_a_value_network_the_critics_bootstrap_from_the_target_value():
    agent = _value_agent()
    last = agent.value_target[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(2.5)
    next_input = torch.randn(7, 2 + 5)  # (s', z) of PEARL's conditioning
    np.testing.assert_allclose(agent._next_value(next_input, torch.tensor(1.0)).numpy(), 2.5)


def test_with_a_value_network_the_critics_fit_gamma_times_the_target_value():
    # rewards 0, V_target held at 2.5 (Polyak step ~0): every Q target is gamma * 2.5 = 1.25
    agent = _value_agent(discount=0.5, polyak=1e-9)
    last = agent.value_target[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(2.5)
    context, batch = _meta_batch(np.random.default_rng(7), 4, 8)
    batch["reward"] = torch.zeros_like(batch["reward"])
    for _ in range(1000):
        agent.update(context, batch)
    with torch.no_grad():
        z = agent.conditioning(agent.encoder(context)[0])[:, None, :].expand(4, 8, -1).reshape(32, -1)
        q1, q2 = agent.critic(torch.cat([batch["obs"].reshape(32, -1), z], -1), batch["action"].reshape(32, -1))
    np.testing.assert_allclose(torch.stack([q1, q2]).numpy(), 1.25, atol=0.05)


def test_the_target_value_takes_polyak_steps_and_the_target_critics_stay():
    agent = _value_agent(polyak=0.1)
    context, batch = _meta_batch(np.random.default_rng(4), 4, 8)
    target_before = [p.clone() for p in agent.value_target.parameters()]
    critic_target_before = [p.clone() for p in agent.critic_target.parameters()]
    losses = agent.update(context, batch)
    assert np.isfinite(losses["value_loss"])
    for old, new, source in zip(target_before, agent.value_target.parameters(), agent.value.parameters()):
        torch.testing.assert_close(new, 0.9 * old + 0.1 * source)
    assert all(torch.equal(a, b) for a, b in zip(critic_target_before, agent.critic_target.parameters()))


def test_the_value_step_regresses_v_on_the_soft_value_of_the_policy():
    # actor and critics held: V(s, z) must come to E_a~pi[min Q(s, a) - alpha log pi(a | s, z)]
    agent = _value_agent()
    context, batch = _meta_batch(np.random.default_rng(5), 4, 8)
    for _ in range(50):
        agent.update(context, batch)  # critics and actor away from their initial weights
    inputs = torch.cat([torch.randn(32, 2), torch.randn(32, 5)], -1)
    alpha = torch.tensor(0.5)
    with torch.no_grad():
        draws = [agent.actor(inputs, generator=agent.generator) for _ in range(2000)]
        soft_value = torch.stack([torch.minimum(*agent.critic(inputs, a)) - alpha * lp for a, lp in draws]).mean(0)
    for _ in range(1500):
        agent._value_step(agent.value, inputs, alpha)
    with torch.no_grad():
        residual = agent.value(inputs)[:, 0] - soft_value
    assert 1 - residual.pow(2).mean() / soft_value.var(unbiased=False) > 0.95  # R^2 of V against the soft value


def test_the_value_network_travels_with_a_checkpoint(tmp_path):
    from ari_twin.base.checkpoint import CheckpointError

    agent = _value_agent()
    context, batch = _meta_batch(np.random.default_rng(6), 2, 4)
    agent.update(context, batch)
    path = agent.save(tmp_path / "pearl_v.pt")
    restored = PEARL(2, 2, agent.config, seed=9)
    restored.load(path)
    for name in ("value", "value_target"):
        for a, b in zip(getattr(agent, name).parameters(), getattr(restored, name).parameters()):
            torch.testing.assert_close(a, b)
    plain = PEARL(2, 2, dataclasses.replace(agent.config, value_network=False), seed=0)
    with pytest.raises(CheckpointError, match="PEARL/pearl/V"):
        plain.load(path)
    with pytest.raises(CheckpointError, match="PEARL/pearl"):
        agent.load(plain.save(tmp_path / "pearl.pt"))
