"""Evaluation: Wilson interval, each outcome on purpose, identical spawns, baselines, CLI report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from depthnav.errors import ConfigError
from depthnav.evaluation import evaluate as ev
from depthnav.evaluation.mine import hard_worlds
from depthnav.cli import app

from conftest import write_world

runner = CliRunner()

# 6 m straight corridor, 1.25 m wide: spawn at the west end, goal at the east end
CORRIDOR = "\n".join(["#" * 26] + ["#SSSS" + "." * 17 + "GGG#"] * 5 + ["#" * 26])
# an L: east along the bottom, then north to the goal
ELL = "\n".join(["#" * 22] + ["#" * 16 + "GGGGG#"] * 4 + ["#" * 16 + "....." + "#"] * 8
                + ["#SSS" + "." * 17 + "#"] * 5 + ["#" * 22])


@pytest.mark.parametrize("k, n, lo, hi", [(7, 10, 0.3968, 0.8922), (0, 10, 0.0, 0.2775), (200, 200, 0.9812, 1.0),
                                          (50, 100, 0.4038, 0.5962)])
def test_wilson_interval_known_values(k, n, lo, hi):
    a, b = ev.wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=1e-4) and b == pytest.approx(hi, abs=1e-4)


class Constant:
    name = "constant"

    def __init__(self, v, w):
        self.action = np.array([v, w], np.float32)

    def reset(self, env):
        pass

    def act(self, obs, env):
        return self.action


@pytest.fixture(scope="module")
def corridor(tmp_path_factory):
    return str(write_world(tmp_path_factory.mktemp("w") / "straight.yaml", CORRIDOR, name="straight"))


def test_success_collision_and_timeout_on_purpose(corridor):
    spec = ev.eval_spec(None, corridor, time_limit_s=60)
    env = spec.make()
    success = ev.run_episode(env, ev.make_controller("map", spec), seed=1)
    assert success.outcome == "success" and success.nav_time_s > 10
    env.reset(seed=1)
    crash = ev.run_episode(env, Constant(0.22, 0.35), seed=1)  # a tight circle in a 1.25 m corridor hits a wall
    assert crash.outcome == "collision" and crash.hit_class == "wall"
    short = ev.eval_spec(None, corridor, 2.0).make()
    idle = ev.run_episode(short, Constant(0.0, 0.0), seed=1)
    assert idle.outcome == "timeout" and idle.steps == 20
    assert idle.longest_standstill_s == pytest.approx(2.0) and crash.longest_standstill_s == 0.0  # held still throughout
    from depthnav.config.schema import RunConfig, StageConfig, TaskConfig

    goal_task = RunConfig(stages=(StageConfig(name="s", world=corridor, max_steps=1),), task=TaskConfig(goal_reward=100.0))
    rewarded = ev.eval_spec(goal_task, corridor, time_limit_s=60)  # the goal terminates the episode: still a success
    assert ev.run_episode(rewarded.make(), ev.make_controller("map", rewarded), seed=1).outcome == "success"
    report = ev.summarize([success, crash, idle], {"policy": "mixed"})
    assert report["success_rate"] == report["collision_rate"] == report["timeout_rate"] == pytest.approx(1 / 3)
    assert report["collisions_by_class"]["wall"] == 1
    assert report["collisions_by_surface"] == {"normal": 1, "dark": 0, "reflective": 0}


def test_every_policy_meets_identical_spawns():
    spec = ev.eval_spec(None, "corridor", time_limit_s=3)
    spawns = []
    for controller in (ev.make_controller("reactive", spec), ev.make_controller("map", spec), Constant(0.1, 0.0)):
        results, _ = ev.evaluate(spec, controller, episodes=4, seed=5)
        spawns.append([r.spawn for r in results])
    assert spawns[0] == spawns[1] == spawns[2]
    assert len(set(spawns[0])) == 4


@pytest.mark.parametrize("kind", ["reactive", "map", "expert"])
def test_baselines_solve_a_simple_world(tmp_path, kind):
    world = str(write_world(tmp_path / "ell.yaml", ELL, name="ell"))
    spec = ev.eval_spec(None, world, time_limit_s=120)
    results, timing = ev.evaluate(spec, ev.make_controller(kind, spec), episodes=5, seed=0)
    assert sum(r.outcome == "success" for r in results) >= 4, [r.outcome for r in results]
    assert timing["decision_ms_p50"] > 0
    assert timing["workers"] == 1 and timing["env_steps_per_s"] * timing["wall_s"] == pytest.approx(sum(r.steps for r in results))


def test_the_expert_leads_to_the_goal_from_poses_off_any_path(tmp_path):
    """DAgger's expert must answer wherever the student drove: dropped at random free poses and headings of
    the L (facing walls, in the far leg, beside the goal), it reaches the goal without a collision."""
    from depthnav.sim.robot import Pose, RADIUS_M

    world = str(write_world(tmp_path / "ell.yaml", ELL, name="ell"))
    spec = ev.eval_spec(None, world, time_limit_s=60)
    env, expert = spec.make(), ev.make_controller("expert", spec)
    rng = np.random.default_rng(3)
    placed = 0
    while placed < 6:
        env.reset(seed=placed)
        x, y = rng.uniform(0.3, 5.2), rng.uniform(0.3, 4.3)
        if not env.world.is_free(x, y, RADIUS_M + 0.3) or env.world.in_goal(x, y):  # the depth rule: 0.2 m
            continue
        env.robot.set_pose(Pose(x, y, rng.uniform(-np.pi, np.pi)))
        expert.reset(env)
        for _ in range(600):
            _, _, terminated, _, _ = env.step(expert.act(None, env))
            assert not terminated, (x, y)
            if env.world.in_goal(env.robot.pose.x, env.robot.pose.y):
                break
        assert env.world.in_goal(env.robot.pose.x, env.robot.pose.y), (x, y)
        placed += 1


RING = "\n".join(["#" * 14] + ["#" + "G" * 12 + "#"] * 2 + ["#" + "." * 12 + "#"] + ["#...######...#"] * 3
                 + ["#" + "." * 12 + "#", "#.....SS.....#", "#" + "." * 12 + "#", "#" * 14])


@pytest.mark.parametrize("yaw, side", [(0.0, "east"), (np.pi, "west")])
def test_the_expert_with_behind_m_goes_on_the_way_the_robot_faces(tmp_path, yaw, side):
    """A ring round an island, the goal across it, the robot below the island's middle: both ways are as
    long, and with behind_m the expert takes the one the robot faces, to the goal."""
    from depthnav.envs.baselines import GoalFieldExpert
    from depthnav.sim.robot import Pose

    world = str(write_world(tmp_path / "ring.yaml", RING, name="ring"))
    spec = ev.eval_spec(None, world, time_limit_s=60)
    env = spec.make()
    env.reset(seed=0)
    env.robot.set_pose(Pose(1.75, 0.625, yaw))
    expert = GoalFieldExpert(spec.task, behind_m=1.0)
    expert.reset(env)
    beside = []  # x where the robot passes the island (y 1.0-1.75 m; the island spans x 1.0-2.5 m)
    for _ in range(600):
        _, _, terminated, _, _ = env.step(expert.act(None, env))
        assert not terminated
        if 1.1 < env.robot.pose.y < 1.65:
            beside.append(env.robot.pose.x)
        if env.world.in_goal(env.robot.pose.x, env.robot.pose.y):
            break
    assert env.world.in_goal(env.robot.pose.x, env.robot.pose.y)
    assert beside and (min(beside) > 2.5 if side == "east" else max(beside) < 1.0)


def test_eval_cli_writes_json_plot_and_video(tmp_path):
    paths = {k: tmp_path / f"out.{k}" for k in ("json", "png", "gif")}
    result = runner.invoke(app, ["eval", "--world", "maze", "--policy", "map", "--episodes", "2", "--time-limit", "20",
                                 "--json", str(paths["json"]), "--plot", str(paths["png"]), "--video", str(paths["gif"])])
    assert result.exit_code == 0, result.output
    # not a terminal (a log file): a plain line per tenth of the episodes instead of the progress bar
    assert "map on maze: 1/2 episodes" in result.output and "map on maze: 2/2 episodes" in result.output
    report = json.loads(paths["json"].read_text())
    for key in ("episodes", "success_rate", "success_ci95", "collision_rate", "collisions_by_class", "timeout_rate",
                "mean_nav_time_s", "mean_path_length_m", "mean_abs_angular_velocity", "spin_rate", "policy", "checkpoint"):
        assert key in report
    assert set(report["collisions_by_class"]) == {"person", "cabinet", "box", "brick", "wall"}
    assert set(report["collisions_by_surface"]) == {"normal", "dark", "reflective"}
    assert paths["png"].read_bytes()[:4] == b"\x89PNG" and paths["gif"].read_bytes()[:3] == b"GIF"


def test_eval_bad_input(tmp_path, monkeypatch):
    result = runner.invoke(app, ["eval", "--world", "atlantis"])
    assert result.exit_code == 2 and "no world named 'atlantis'" in result.output
    result = runner.invoke(app, ["eval", "--checkpoint", str(tmp_path / "none.pt")])
    assert result.exit_code == 2 and "no such file (expected a checkpoint file)" in result.output
    monkeypatch.setattr(ev, "PAPER_CHECKPOINT", tmp_path / "paper.pt")
    monkeypatch.setattr(ev, "STUDENT_CHECKPOINT", tmp_path / "student.pt")
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["eval"])
    assert result.exit_code == 2 and "no checkpoint" in result.output


def test_eval_set_overrides_the_sensor_pipeline_task_or_safety_stop(tmp_path):
    cfg = ev.override(None, ["preprocess.inpaint=false", "task.v_max=0.1", "safety.stop_m=0.4"])
    assert cfg.preprocess.inpaint is False and cfg.task.v_max == 0.1 and cfg.safety.stop_m == 0.4
    result = runner.invoke(app, ["eval", "--policy", "map", "--world", "maze", "--episodes", "1", "--set", "network.fc1=3"])
    assert result.exit_code == 2 and "expected camera.*, preprocess.*, task.* or safety.*" in result.output
    result = runner.invoke(app, ["eval", "--policy", "map", "--world", "maze", "--episodes", "1", "--set", "safety.stop_m=-1"])
    assert result.exit_code == 2 and "safety.stop_m: must be in [0, 2] m" in result.output
    result = runner.invoke(app, ["eval", "--policy", "map", "--world", "maze", "--episodes", "1", "--set", "task.v_max=9"])
    assert result.exit_code == 2 and "task.v_max: must be in (0, 0.22]" in result.output


def test_generated_worlds_report_outcomes_by_family():
    from depthnav.config.schema import GeneratorConfig
    from depthnav.sim.worldgen import generate

    spec = ev.eval_spec(None, "procedural:validation", time_limit_s=1)
    results, _ = ev.evaluate(spec, Constant(0.1, 0.0), episodes=6, seed=0)
    assert [r.family for r in results] == [generate(GeneratorConfig(), "validation", s).description.split(";")[0]
                                           for s in range(6)]
    assert [r.world for r in results] == [f"procedural-validation-{s}" for s in range(6)]  # mined for replay_worlds
    report = ev.summarize(results, {"policy": "constant"})
    assert sum(sum(c.values()) for c in report["by_family"].values()) == 6
    assert set(report["by_family"]) == {r.family for r in results}
    assert ev.summarize(ev.evaluate(ev.eval_spec(None, "corridor", 1), Constant(0.1, 0.0), 1, 0)[0], {})["by_family"] == {}


def test_pick_copies_the_best_on_validation_and_refuses_held_out_worlds(tmp_path):
    """Two candidates on the same episodes, neither reaching the goal: one drives straight at full speed into a
    wall, one stands still; the pick is the one with fewer collisions, copied byte for byte."""
    import torch

    from depthnav.config.schema import NetworkConfig, RunConfig, StageConfig
    from depthnav.rl import checkpoint as ckpt
    from depthnav.rl.policy import ActorCritic

    config = RunConfig(stages=(StageConfig(name="s", world="maze", max_steps=1),), network=NetworkConfig(fc1=32, fc2=32))
    paths = []
    for name, v_bias in (("fast", 5.0), ("still", -5.0)):  # tanh(5): full speed ahead; tanh(-5): v = 0
        torch.manual_seed(0)
        policy = ActorCritic(config.network, (1, 27, 64), config.task.v_max, config.task.w_max)
        with torch.no_grad():
            policy.actor_head.weight.zero_()
            policy.actor_head.bias[:2] = torch.tensor([v_bias, 0.0])
        paths.append(tmp_path / f"{name}.pt")
        ckpt.save(paths[-1], ckpt.policy_payload(policy, config))
    out, report = tmp_path / "picked.pt", tmp_path / "pick.json"
    args = ["pick", *map(str, paths), "--out", str(out), "--world", "maze", "--episodes", "2", "--time-limit", "20",
            "--json", str(report)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    r = json.loads(report.read_text())
    rates = {Path(c["checkpoint"]).stem: c["collision_rate"] for c in r["candidates"]}
    assert rates["still"] == 0.0 and rates["fast"] > 0  # straight ahead at 0.22 m/s meets a wall within 4.4 m
    assert [e["outcome"] for e in r["candidates"][0]["per_episode"]] == ["collision"] * 2
    assert r["picked"] == str(paths[1]) and out.read_bytes() == paths[1].read_bytes()  # no success: fewest collisions
    # run again with one more candidate (after an interruption, or adding students): finished reports stand, a
    # copy of a finished file included
    saved = tmp_path / "picked.pick-reports.json"
    assert len(json.loads(saved.read_text())["reports"]) == 2
    copy = tmp_path / "fast-again.pt"
    copy.write_bytes(paths[0].read_bytes())
    result = runner.invoke(app, [*args[:3], str(copy), *args[3:]])
    assert result.exit_code == 0, result.output
    again = json.loads(report.read_text())
    assert [c["wall_s"] for c in again["candidates"][:2]] == [c["wall_s"] for c in r["candidates"]]  # reused
    assert again["candidates"][2]["checkpoint"] == str(copy)  # the same bytes under another name: reused too
    assert again["candidates"][2]["wall_s"] == r["candidates"][0]["wall_s"]
    saved.write_text("{not json")
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "pick-reports.json" in result.output and "Traceback" not in result.output
    saved.unlink()
    for world in ("unseen", "procedural:test"):
        result = runner.invoke(app, ["pick", str(paths[0]), "--out", str(tmp_path / "x.pt"), "--world", world])
        assert result.exit_code == 2 and "held-out" in result.output and not (tmp_path / "x.pt").exists()
    (tmp_path / "bad.pt").write_bytes(b"")
    result = runner.invoke(app, ["pick", str(paths[0]), str(tmp_path / "bad.pt"), "--out", str(tmp_path / "x.pt"), "--world", "maze"])
    assert result.exit_code == 2 and "bad.pt" in result.output and not (tmp_path / "x.pt").exists()
    # behind a safety stop: every candidate drives with it and the copy keeps it in its config, weights untouched
    result = runner.invoke(app, [*args[:3], "--out", str(tmp_path / "safe.pt"), *args[5:], "--set", "safety.stop_m=0.5"])
    assert result.exit_code == 0, result.output
    r = json.loads(report.read_text())
    assert r["overrides"] == ["safety.stop_m=0.5"] and r["candidates"][0]["overrides"] == ["safety.stop_m=0.5"]
    safe, safe_config, _ = ckpt.load_policy(tmp_path / "safe.pt")
    source, source_config, _ = ckpt.load_policy(Path(r["picked"]))
    assert safe_config.safety.stop_m == 0.5 and source_config.safety.stop_m == 0.0
    assert all(torch.equal(a, b) for a, b in zip(safe.state_dict().values(), source.state_dict().values()))
    result = runner.invoke(app, [*args[:3], "--out", str(tmp_path / "y.pt"), *args[5:], "--set", "task.v_max=0.1"])
    assert result.exit_code == 2 and "safety.* KEY=VALUE" in result.output and not (tmp_path / "y.pt").exists()
    # finalists: the best one of the first round drives one more episode (seed 2), and the pick is made there
    result = runner.invoke(app, [*args[:3], "--out", str(tmp_path / "f.pt"), *args[5:], "--finalists", "1",
                                 "--confirm-episodes", "1"])
    assert result.exit_code == 0, result.output
    r = json.loads(report.read_text())
    assert [c["seed"] for c in r["confirmation"]] == [2] and r["confirmation"][0]["episodes"] == 1
    assert r["picked"] == r["confirmation"][0]["checkpoint"] == str(paths[1])
    result = runner.invoke(app, [*args[:3], "--out", str(tmp_path / "g.pt"), *args[5:], "--finalists", "2"])
    assert result.exit_code == 2 and "go together" in result.output and not (tmp_path / "g.pt").exists()


def test_the_learned_controller_acts_as_policy_act_without_the_critic():
    import torch

    from depthnav.config.schema import NetworkConfig
    from depthnav.rl.policy import ActorCritic

    torch.manual_seed(0)
    policy = ActorCritic(NetworkConfig(fc1=32, fc2=32), (1, 27, 64), 0.22, 0.5)
    obs = np.random.default_rng(0).normal(size=(1, 27, 64)).astype(np.float32)
    for stochastic in (False, True):
        torch.manual_seed(1)
        expected = policy.act(torch.from_numpy(obs[None]), deterministic=not stochastic)[0][0].numpy()
        torch.manual_seed(1)
        assert np.array_equal(ev.LearnedController(policy, stochastic).act(obs, None), expected)


# -- depthnav hard-worlds: mined from real eval reports on the train split --------------------------------
def _report(tmp_path, name, controller, world="procedural:train", episodes=4, seed=0):
    results, _ = ev.evaluate(ev.eval_spec(None, world, time_limit_s=3, sim="fast"), controller, episodes, seed)
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps({**ev.summarize(results, {"world": world}), "per_episode": ev.results_json(results)}))
    return path, results


def test_hard_worlds_are_the_failed_train_worlds_the_teacher_drove(tmp_path):
    stall, stalled = _report(tmp_path, "stall", Constant(0.0, 0.0))  # 3 s of standing still: every episode times out
    indices = sorted({int(r.world.rsplit("-", 1)[1]) for r in stalled})
    assert hard_worlds(stall) == indices
    assert hard_worlds(stall, teacher_report=stall) == []  # the teacher failed there too: nothing its labels mend
    other, _ = _report(tmp_path, "other", Constant(0.0, 0.0), seed=7)
    with pytest.raises(ConfigError, match="not the same episodes"):
        hard_worlds(stall, teacher_report=other)


def test_bad_reports_are_one_line_and_exit_2(tmp_path):
    validation, _ = _report(tmp_path, "validation", Constant(0.0, 0.0), world="procedural:validation", episodes=1)
    (tmp_path / "bad.json").write_bytes(b"\xff\xfe not json")
    for path, message in ((validation, "procedural:train"), (tmp_path / "bad.json", "not a JSON eval report"),
                          (tmp_path / "missing.json", "no such file")):
        out = subprocess.run([sys.executable, "-m", "depthnav.cli", "hard-worlds", str(path)], capture_output=True,
                             text=True, timeout=120)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_the_failure_breakdown_reads_the_situation_of_each_failure():
    from depthnav.envs.episodes import EpisodeResult
    from depthnav.evaluation.evaluate import failures

    def episode(outcome, command, remaining, goal=(5.0, 0.0), geodesic=5.5, stood=0.0):
        return EpisodeResult(0, outcome, 10, 1.0, 1.0, 0.1, False, None, None, (0.0, 0.0, 0.0), goal=goal,
                             geodesic_m=geodesic, spl=0.0, last_command=command, remaining_m=remaining,
                             longest_standstill_s=stood)

    out = failures([episode("collision", (0.0, 0.5), 4.0, stood=30.0), episode("collision", (0.2, 0.1), 4.0),
                    episode("collision", (0.01, -0.5), 2.0, stood=9.9), episode("timeout", (0.0, 0.0), 0.8, stood=60.0),
                    episode("timeout", (0.1, 0.0), 7.0), episode("timeout", (0.0, 0.0), None),
                    episode("success", (0.2, 0.0), 0.0, geodesic=10.0, stood=20.0),
                    episode("collision", (-0.1, 0.0), 3.0, geodesic=10.0)])
    assert out["collisions_turning_in_place"] == 2 and out["collisions_driving"] == 1
    assert out["collisions_reversing"] == 1  # backing into what the camera does not see
    assert out["failures_after_standing_still"] == {"collision": 1, "timeout": 1}  # successes do not count
    # a timeout with no path left to measure ended beside an obstacle, inside the grown map's margin
    assert out["timeouts_by_remaining_m"] == {"<1.5": 1, "1.5-5": 0, ">=5": 1, "beside_obstacle": 1}
    assert out["success_by_detour"]["<1.2"] == {"success": 0, "episodes": 6}  # 5.5 m for 5 m of line
    assert out["success_by_detour"][">=1.6"] == {"success": 1, "episodes": 2}  # 10 m for 5 m
