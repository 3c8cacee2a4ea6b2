"""The experiments' shared command line: documented config fields, generated flags, file + flag resolution."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

from ari_twin.learning.experiments.configs import field_docs
from ari_twin.learning.experiments.crowdnav_sac import CrowdNavSACConfig
from ari_twin.learning.experiments.entry import config_flags, experiment_parser, parse_config
from ari_twin.learning.experiments.meta_rl import MetaConfig
from ari_twin.learning.experiments.meta_social import SocialMetaConfig
from ari_twin.learning.experiments.planning_oracle import PlannerConfig
from ari_twin.learning.experiments.racer_transfer import RacerTransferConfig
from ari_twin.learning.experiments.rollout_policy import RolloutPolicyConfig
from ari_twin.learning.experiments.sac_pendulum import PendulumConfig
from ari_twin.learning.experiments.social_nav_bench import SocialNavBenchConfig
from ari_twin.learning.navigation.crowd_env import CrowdNavConfig
from ari_twin.learning.rl.pearl import PEARLConfig
from ari_twin.learning.rl.sac import SACConfig
from ari_twin.learning.rl.successor import TransferConfig

CONFIGS = [
    MetaConfig,
    SocialMetaConfig,
    RacerTransferConfig,
    PendulumConfig,
    PEARLConfig,
    SACConfig,
    TransferConfig,
    SocialNavBenchConfig,
    CrowdNavSACConfig,
    CrowdNavConfig,
    PlannerConfig,
    RolloutPolicyConfig,
]


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_every_config_field_has_a_docstring(cls):
    docs = field_docs(cls)
    assert sorted(docs) == sorted(f.name for f in dataclasses.fields(cls))
    assert all(text.strip() for text in docs.values())


def test_flags_cover_every_leaf_field_with_dotted_names_for_nested_configs():
    dests = [dest for dest, _ in config_flags(SocialMetaConfig)]
    assert "experiments" in dests and "meta.iterations" in dests and "meta.pearl.kl_weight" in dests
    top_level = len(dataclasses.fields(SocialMetaConfig)) - 1  # all but `meta`, whose fields are dotted
    assert len(dests) == top_level + len(dataclasses.fields(MetaConfig)) - 1 + len(dataclasses.fields(PEARLConfig))


def test_file_then_flags_then_validation(tmp_path):
    path = tmp_path / "config.json"
    path.write_text(json.dumps({"tasks": 3, "agent": {"epsilon": 0.3, "bins": 5}}))
    parser = experiment_parser(None, tmp_path, RacerTransferConfig)
    argv = ["--config", str(path), "--runs", "2", "--agent.epsilon", "0.5", "--agents", "QL,SF-QL"]
    args, config = parse_config(parser, RacerTransferConfig, argv)
    assert (config.tasks, config.runs, config.agents) == (3, 2, ("QL", "SF-QL"))
    assert (config.agent.epsilon, config.agent.bins) == (0.5, 5)  # the flag over the file, the file over defaults
    assert args.out == tmp_path


def test_float_tuples_parse_as_numbers_and_bad_weights_fail_before_work():
    parser = experiment_parser(None, Path("results"), CrowdNavSACConfig)
    argv = ["--env.reward", "d65", "--env.d65-weights", "0.4,0.3,0.1,0.1,0.1"]
    _, config = parse_config(parser, CrowdNavSACConfig, argv)
    assert config.env.d65_weights == (0.4, 0.3, 0.1, 0.1, 0.1)
    with pytest.raises(SystemExit):
        parse_config(parser, CrowdNavSACConfig, ["--env.d65-weights", "0.4,x"])
    with pytest.raises(SystemExit):
        parse_config(parser, CrowdNavSACConfig, ["--env.d65-weights", "0.5,0.5"])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--runs", "x"], "invalid int value"),
        (["--agent.learning-rate", "nan"], "finite number"),
        (["--agent.discount", "1.5"], "discount must be in"),
        (["--agents", "QL,DQN"], "unknown algorithm"),
    ],
)
def test_bad_flags_are_one_line_parser_errors(argv, message, capsys):
    parser = experiment_parser(None, Path("results"), RacerTransferConfig)
    with pytest.raises(SystemExit) as exit_info:
        parse_config(parser, RacerTransferConfig, argv)
    assert exit_info.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert message in last and "Traceback" not in last


def test_help_shows_the_field_docstrings():
    result = subprocess.run(
        [sys.executable, "-m", "ari_twin.learning.experiments.meta_social", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "--meta.pearl.kl-weight" in result.stdout and "Meta-training iterations" in result.stdout
