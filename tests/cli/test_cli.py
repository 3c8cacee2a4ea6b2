"""The ari-twin command line: info, export-urdf, play-motion videos, errors."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import imageio.v3 as iio
import pytest

from ari_twin.cli.main import main
from ari_twin.learning.navigation.crowd_env import CrowdNavConfig
from ari_twin.learning.rl.sac import SAC, SACConfig
from tests.conftest import FIXTURES


def test_info_json_lists_joints_actuators_sensors_cameras_sites(capsys):
    assert main(["info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    names = {j["name"] for j in info["joints"]}
    assert {"head_1_joint", "arm_right_4_joint", "wheel_left_joint"} <= names
    assert len(info["actuators"]) == 14
    assert "head_front_camera" in info["cameras"] and "front_three_quarter" in info["cameras"]
    assert {"front_fisheye_camera", "arm_left_tool"} <= set(info["sites"])
    assert "head_1_joint_pos" in info["sensors"]


def test_export_urdf(tmp_path, capsys):
    out = tmp_path / "nested" / "ari.urdf"
    assert main(["export-urdf", str(out)]) == 0
    assert out.read_text().startswith("<?xml")


def test_play_motion_writes_an_mp4_with_the_requested_frames(tmp_path):
    out = tmp_path / "close.mp4"
    args = ["play-motion", "close_hands", "--motions", str(FIXTURES / "motions.yaml"), "--video", str(out)]
    assert main([*args, "--width", "160", "--height", "120", "--fps", "10"]) == 0
    frames = list(iio.imiter(out))
    assert len(frames) == int((2.0 + 2 * 0.5) * 10) + 1
    assert frames[0].shape == (120, 160, 3)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["play-motion", "nope", "--motions", str(FIXTURES / "motions.yaml"), "--video", "x.mp4"], "no motion named"),
        (["play-motion", "close_hands", "--motions", str(FIXTURES / "motions.yaml"), "--video", "x.avi"], ".mp4"),
        (
            [
                "play-motion",
                "close_hands",
                "--motions",
                str(FIXTURES / "motions.yaml"),
                "--video",
                "x.mp4",
                "--camera",
                "nope",
            ],
            "unknown camera 'nope'",
        ),
    ],
)
def test_bad_requests_fail_with_a_message_and_leave_no_file(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_console_script_runs_in_a_subprocess():
    result = subprocess.run(
        [sys.executable, "-m", "ari_twin.cli.main", "info"], capture_output=True, text=True, check=True
    )
    assert "head_2_joint" in result.stdout


def test_render_command_writes_the_video_and_ground_truth(tmp_path, capsys):
    out, gt = tmp_path / "world.mp4", tmp_path / "gt"
    args = [
        "render",
        "--seconds",
        "0.2",
        "--people",
        "1",
        "--views",
        "fisheye",
        "--out",
        str(out),
        "--export-gt",
        str(gt),
    ]
    assert main(args) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert len(list(iio.imiter(out))) == 6  # 0.2 s at 30 fps
    assert json.loads((gt / "world.json").read_text())["people"][0]["height_m"] > 1.4
    assert (gt / "fisheye" / "gt" / "gt.txt").is_file()


def test_render_command_with_ari_conversing_records_its_turns(tmp_path, capsys):
    out, gt = tmp_path / "talk.mp4", tmp_path / "gt"
    args = ["render", "--ari-converses", "--seconds", "1", "--people", "2", "--seed", "3", "--views", "external"]
    assert main([*args, "--annotate", "--out", str(out), "--export-gt", str(gt)]) == 0
    assert len(list(iio.imiter(out))) == 30
    (turn,) = json.loads((gt / "world.json").read_text())["ari_turns"]  # ARI takes the first turn in this world
    assert turn["start_s"] < 0.1 < turn["speech_start_s"] < turn["end_s"] and turn["violations"] == 0
    assert len(turn["text"].split()) >= 3


def test_render_command_rejects_a_bad_view_before_any_work(tmp_path, capsys):
    assert main(["render", "--views", "thermal", "--out", str(tmp_path / "w.mp4")]) == 2
    assert "unknown view" in capsys.readouterr().err and not (tmp_path / "w.mp4").exists()


def test_demo_command_plays_the_demo_motions(tmp_path, capsys):
    out = tmp_path / "demo.mp4"
    assert main(["demo", "--out", str(out), "--width", "64", "--height", "48", "--fps", "2"]) == 0
    frames = list(iio.imiter(out))
    assert frames[0].shape == (48, 64, 3) and len(frames) > 10


def test_nav_bench_prints_the_table_and_writes_the_scores(tmp_path, capsys):
    out = tmp_path / "bench" / "orca.json"
    args = ["nav-bench", "--policy", "orca", "--scenario", "frontal-approach", "--episodes", "2", "--visible"]
    assert main([*args, "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "orca on frontal-approach (ARI's base, robot visible, fast fidelity), 2 episodes, seed 0" in printed
    assert "success" in printed and f"wrote {out}" in printed
    result = json.loads(out.read_text())
    assert result["policy"] == "orca" and result["episodes"] == 2 and len(result["per_episode"]) == 2
    assert result["setting"]["visible"] is True and result["setting"]["holonomic"] is False


def test_nav_bench_video_shows_the_first_episode_in_the_mujoco_world(tmp_path, capsys):
    out = tmp_path / "frontal.mp4"
    args = ["nav-bench", "--policy", "go-to-goal", "--scenario", "frontal-approach", "--visible", "--video", str(out)]
    assert main(args) == 0
    assert "go-to-goal on frontal-approach: success after" in capsys.readouterr().out
    frames = iio.imread(out)
    assert frames.shape[1:] == (480, 640, 3) and 20 <= len(frames) <= 45  # one frame a step, about 8.5 s at 4 fps


def test_nav_bench_scores_a_trained_checkpoint(tmp_path, capsys):
    path = SAC(7 + 5 * 5, 2, SACConfig(hidden=(16, 16))).save_policy(
        tmp_path / "nav.pt", {"env": dataclasses.asdict(CrowdNavConfig())}
    )
    out = tmp_path / "nav.json"
    args = ["nav-bench", "--policy", str(path), "--scenario", "circle-crossing", "--episodes", "2", "--json", str(out)]
    assert main(args) == 0
    assert "nav on circle-crossing (ARI's base" in capsys.readouterr().out
    assert json.loads(out.read_text())["policy"] == "nav"
    assert main([*args, "--holonomic"]) == 2  # a policy for ARI's base does not drive the holonomic robot
    assert "drives ARI's base; give --holonomic exactly when it does" in capsys.readouterr().err


def test_nav_bench_drives_a_policy_behind_the_shield(tmp_path, capsys):
    out = tmp_path / "shielded.json"
    args = ["nav-bench", "--policy", "go-to-goal", "--scenario", "circle-crossing", "--episodes", "4", "--json"]
    assert main([*args, str(tmp_path / "plain.json")]) == 0
    assert main([*args, str(out), "--shield"]) == 0
    assert "go-to-goal+shield on circle-crossing" in capsys.readouterr().out
    plain, shielded = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("plain", "shielded"))
    assert shielded["policy"] == "go-to-goal+shield"
    assert shielded["collision_rate"] < plain["collision_rate"] == 1.0  # blind people run into a straight line


def test_nav_bench_takes_the_shields_look_ahead_and_margin_only_with_the_shield(tmp_path, capsys):
    args = ["nav-bench", "--policy", "go-to-goal", "--scenario", "circle-crossing", "--episodes", "2"]
    assert main([*args, "--shield-margin", "0.2"]) == 2
    assert "--shield-replacement set the shield: give --shield" in capsys.readouterr().err
    assert main([*args, "--shield", "--shield-horizon", "0"]) == 2  # a look-ahead must be > 0
    assert "--shield-horizon" in capsys.readouterr().err
    out = tmp_path / "tuned.json"
    tuned = ["--shield", "--shield-horizon", "2", "--shield-margin", "0.2", "--shield-replacement", "dwa"]
    assert main([*args, *tuned, "--json", str(out)]) == 0
    assert json.loads(out.read_text())["policy"] == "go-to-goal+shield"


def test_nav_bench_lists_every_peer_and_scenario_of_the_library():
    from ari_twin.cli import nav_bench
    from ari_twin.learning.navigation.peers import PEERS
    from ari_twin.learning.navigation.scenarios import BUILDERS
    from ari_twin.learning.navigation.shield import REPLACEMENTS

    assert tuple(PEERS) == nav_bench.POLICIES and tuple(BUILDERS) == nav_bench.SCENARIOS
    assert REPLACEMENTS == nav_bench.REPLACEMENTS
