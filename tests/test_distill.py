"""DAgger distillation: a real (tiny) run end to end, the regression itself, and refusals."""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from depthnav.rl import checkpoint as ckpt
from depthnav.rl.checkpoint import load_policy
from depthnav.cli import app
from depthnav.config.strictyaml import Invalid
from depthnav.config.schema import NetworkConfig, ObservationConfig, RunConfig, StageConfig, TaskConfig
from depthnav.config.distill import DistillConfig, load_distill_config
from depthnav.rl.distill import _fit, distill, keyframe_weights, normalized
from depthnav.rl.policy import ActorCritic

runner = CliRunner()


def save_policy(path: Path, kind: str, seed: int = 0, task: TaskConfig = TaskConfig(), **observation) -> Path:
    config = RunConfig(stages=(StageConfig(name="s", world="maze", max_steps=1),), task=task,
                       observation=ObservationConfig(kind=kind, **observation), network=NetworkConfig(fc1=32, fc2=32))
    shape = (35,) if kind == "ranges" else (1, 27, 64)
    torch.manual_seed(seed)
    policy = ActorCritic(config.network, shape, config.task.v_max, config.task.w_max, v_min=config.task.v_min)
    ckpt.save(path, ckpt.policy_payload(policy, config))
    return path


def test_fit_pulls_the_student_onto_the_teachers_actions():
    config = DistillConfig(teacher="t.pt", epochs=30, lr=3e-3, network=NetworkConfig(fc1=32, fc2=32))
    torch.manual_seed(1)
    student = ActorCritic(config.network, (1, 27, 64), config.task.v_max, config.task.w_max)
    rng = np.random.default_rng(0)
    side = rng.integers(2, size=256)  # an obstacle on the left or the right half: the teacher turns away
    obs = rng.normal(0, 0.1, (256, 1, 27, 64))
    obs[side == 0, :, :, :32] -= 0.8
    obs[side == 1, :, :, 32:] -= 0.8
    obs = obs.astype(np.float16)
    actions = np.stack([np.full(256, 0.2), np.where(side == 0, -0.4, 0.4)], 1).astype(np.float32)

    def error() -> float:
        with torch.no_grad():
            pred = student.squash(student.distribution(torch.from_numpy(obs.astype(np.float32))).mean)
        return float((normalized(pred, config.task) - normalized(torch.from_numpy(actions), config.task)).pow(2).mean())

    before = error()
    _fit(student, torch.optim.Adam(student.actor_parameters(), lr=config.lr), obs, actions, config)
    assert error() < 0.3 * before


def fitted_turns(obs: np.ndarray, actions: np.ndarray, goal_planes: int = 0, **options) -> torch.Tensor:
    """The turn rates a small student with command planes predicts on `obs` after 20 epochs of `_fit` on them."""
    config = DistillConfig(teacher="t.pt", epochs=20, lr=3e-3, network=NetworkConfig(fc1=32, fc2=32),
                           action_planes=True, **options)
    torch.manual_seed(1)
    student = ActorCritic(config.network, obs.shape[1:], config.task.v_max, config.task.w_max)
    _fit(student, torch.optim.Adam(student.actor_parameters(), lr=config.lr), obs, actions, config, goal_planes)
    with torch.no_grad():
        return student.squash(student.distribution(torch.from_numpy(obs.astype(np.float32))).mean)[:, 1]


def test_action_dropout_hides_the_command_planes_from_part_of_the_fit():
    """A copy task (the label's turn rate is the one in the command plane; the frame is noise): a student fitted
    with the planes always shown copies it, one fitted with most planes zeroed cannot; both judged with planes."""
    rng = np.random.default_rng(0)
    w = rng.uniform(-0.4, 0.4, 256)
    obs = np.concatenate([rng.normal(0, 0.1, (256, 1, 27, 64)), np.full((256, 1, 27, 64), 0.5),
                          np.broadcast_to((w / 0.5)[:, None, None, None], (256, 1, 27, 64))], 1).astype(np.float16)
    actions = np.stack([np.full(256, 0.11), w], 1).astype(np.float32)
    turn = torch.from_numpy(w).float()
    errors = {p: float((fitted_turns(obs, actions, action_dropout=p) - turn).pow(2).mean()) for p in (0.0, 0.9)}
    assert errors[0.0] < 0.5 * errors[0.9]
    # pointgoal: the goal's planes follow the command's; the dropout still hides the command (as much as without
    # them), not the goal's last two planes
    with_goal = np.concatenate([obs, np.full((256, 3, 27, 64), 0.3, np.float16)], 1)
    hidden = float((fitted_turns(with_goal, actions, goal_planes=3, action_dropout=0.9) - turn).pow(2).mean())
    assert hidden > 0.5 * errors[0.9] and errors[0.0] < 0.5 * hidden
    with pytest.raises(Invalid, match="action_planes"):
        DistillConfig(teacher="t.pt", action_dropout=0.5)


def test_distill_end_to_end_writes_a_depth_student(tmp_path):
    teacher = save_policy(tmp_path / "teacher.pt", "ranges")
    cfg = tmp_path / "student.yaml"
    cfg.write_text(f"teacher: {teacher}\nworlds: [maze, procedural:train]\nrounds: 2\nframes_per_round: 120\n"
                   "epochs: 1\nvalidation_episodes: 2\nvalidation_time_s: 2\nnetwork: {fc1: 32, fc2: 32}\n")
    # --seed and --set override the file, as with train
    result = runner.invoke(app, ["distill", str(cfg), "--run-dir", str(tmp_path / "run"), "--seed", "3",
                                 "--set", "preprocess.keep_rows=20", "--set", "action_planes=true"])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(open(tmp_path / "run" / "metrics.csv")))
    assert [int(r["frames"]) for r in rows] == [120, 240]  # aggregated over rounds
    assert float(rows[0]["beta"]) == 1.0 and float(rows[1]["beta"]) == 0.5
    policy, config, data = load_policy(tmp_path / "run" / "student.pt")
    # the previous command's two planes follow the frame (action_planes)
    assert config.observation.kind == "depth" and policy.input_shape == (3, 20, 64) and config.seed == 3
    assert config.observation.action_planes
    assert (tmp_path / "run" / "distill_curve.png").read_bytes()[:4] == b"\x89PNG"
    # every round's student is kept beside the pick, an ordinary policy file too
    rounds = [load_policy(tmp_path / "run" / "rounds" / f"round{k}.pt") for k in (0, 1)]
    assert [r[2]["distill_round"] for r in rounds] == [0, 1]
    best = ckpt.load(tmp_path / "run" / "student.pt")
    picked = rounds[best["distill_round"]][0].state_dict()
    assert all(torch.equal(picked[k], best["policy"][k]) for k in best["policy"])
    # the student is an ordinary policy: export refuses the teacher, takes the student
    result = runner.invoke(app, ["export", "--checkpoint", str(teacher), "--out", str(tmp_path / "exp")])
    assert result.exit_code == 2 and "teacher sees the ground-truth map" in result.output


def test_a_student_setting_only_the_run_config_refuses_is_one_line_naming_the_file(tmp_path):
    """A crop as tall as the image is refused when the file is read, not as a traceback after the teacher loads."""
    cfg = tmp_path / "student.yaml"
    cfg.write_text("teacher: expert\nworlds: [maze]\n")
    result = runner.invoke(app, ["distill", str(cfg), "--run-dir", str(tmp_path / "run"),
                                 "--set", "preprocess.keep_rows=36"])
    assert result.exit_code == 2
    assert f"{cfg}: preprocess.keep_rows: must be < 36" in " ".join(result.output.split())
    assert not (tmp_path / "run").exists()


def test_an_interrupted_distillation_resumes_to_the_uninterrupted_result(tmp_path):
    """Killed after round 0 (Ctrl-C in the round's report), `depthnav resume` redoes nothing and ends with the
    student, metrics and pick of a run that was never stopped."""
    teacher = save_policy(tmp_path / "teacher.pt", "ranges")
    cfg = tmp_path / "student.yaml"
    cfg.write_text(f"teacher: {teacher}\nworlds: [maze]\nrounds: 2\nframes_per_round: 120\n"
                   "epochs: 2\nvalidation_episodes: 1\nvalidation_time_s: 1\nsim: fast\nworkers: 1\n"
                   "network: {fc1: 32, fc2: 32}\n")
    config = load_distill_config(cfg)
    distill(config, tmp_path / "straight", False, lambda row: None)

    def stop(row: dict) -> None:
        raise KeyboardInterrupt

    try:
        distill(config, tmp_path / "stopped", False, stop)
    except KeyboardInterrupt:
        pass
    assert (tmp_path / "stopped" / "data" / "round0.npz").exists() and not (tmp_path / "stopped" / "summary.json").exists()
    result = runner.invoke(app, ["resume", str(tmp_path / "stopped")])
    assert result.exit_code == 0, result.output
    assert "round 0:" not in result.output and "round 1:" in result.output
    drop = lambda rows: [{k: v for k, v in r.items() if not k.endswith("_s")} for r in rows]  # noqa: E731 - timings
    rows = {name: drop(csv.DictReader(open(tmp_path / name / "metrics.csv"))) for name in ("straight", "stopped")}
    assert rows["stopped"] == rows["straight"] and len(rows["straight"]) == 2
    for name in ("latest.pt", "student.pt", "rounds/round0.pt", "rounds/round1.pt"):
        a, b = ckpt.load(tmp_path / "straight" / name), ckpt.load(tmp_path / "stopped" / name)
        assert a["distill_round"] == b["distill_round"]
        assert all(torch.equal(a["policy"][k], b["policy"][k]) for k in a["policy"])
    assert not (tmp_path / "stopped" / "data").exists()  # the aggregate is dropped once the run is done
    result = runner.invoke(app, ["resume", str(tmp_path / "stopped")])
    assert result.exit_code == 2 and "already finished" in result.output


def test_resume_of_a_distillation_with_bad_state_is_one_line(tmp_path):
    teacher = save_policy(tmp_path / "teacher.pt", "ranges")
    cfg = tmp_path / "student.yaml"
    cfg.write_text(f"teacher: {teacher}\nworlds: [maze]\nrounds: 2\nframes_per_round: 100\nepochs: 1\n"
                   "validation_episodes: 1\nvalidation_time_s: 1\nsim: fast\nworkers: 1\nnetwork: {fc1: 32, fc2: 32}\n")
    run = tmp_path / "run"

    def stop(row: dict) -> None:
        raise KeyboardInterrupt

    try:
        distill(load_distill_config(cfg), run, False, stop)
    except KeyboardInterrupt:
        pass
    (run / "data" / "round0.npz").write_bytes(b"not numpy")
    result = runner.invoke(app, ["resume", str(run)])
    assert result.exit_code == 2 and "round0.npz" in result.output and "Traceback" not in result.output
    save_policy(teacher, "ranges")  # the same weights, but a new file: fine; other weights are not
    torch.manual_seed(5)
    other = ActorCritic(NetworkConfig(fc1=32, fc2=32), (35,), 0.22, 2.84)
    data = ckpt.load(teacher)
    ckpt.save(teacher, {**data, "policy": other.state_dict()})
    result = runner.invoke(app, ["resume", str(run)])
    assert result.exit_code == 2 and "teacher changed" in result.output
    (run / "latest.pt").write_bytes(b"")
    result = runner.invoke(app, ["resume", str(run)])
    assert result.exit_code == 2 and "latest.pt" in result.output


def test_distill_from_the_map_expert(tmp_path):
    """teacher: expert labels with the map planner's field; its episodes end at the goal; no teacher file."""
    cfg = tmp_path / "student.yaml"
    cfg.write_text("teacher: expert\nworlds: [corridor]\nrounds: 1\nframes_per_round: 1500\nepochs: 1\n"
                   "validation_episodes: 1\nvalidation_time_s: 2\nsim: fast\nnetwork: {fc1: 32, fc2: 32}\n")
    result = runner.invoke(app, ["distill", str(cfg), "--run-dir", str(tmp_path / "run")])
    assert result.exit_code == 0, result.output
    row = next(csv.DictReader(open(tmp_path / "run" / "metrics.csv")))
    # the expert drives round the corridor ring to its goal in a few hundred steps: 1,500 frames are several episodes,
    # none of them a collision
    assert int(row["episodes"]) >= 3 and int(row["collision_episodes"]) == 0
    _, config, _ = load_policy(tmp_path / "run" / "student.pt")
    assert config.observation.kind == "depth" and config.observation.history == 1


def test_distill_refuses_a_depth_teacher_and_bad_files(tmp_path):
    depth = save_policy(tmp_path / "depth.pt", "depth")
    cfg = tmp_path / "s.yaml"
    cfg.write_text(f"teacher: {depth}\nrounds: 1\n")
    result = runner.invoke(app, ["distill", str(cfg), "--run-dir", str(tmp_path / "run")])
    assert result.exit_code == 2 and "not a ranges teacher" in result.output
    assert not (tmp_path / "run").exists()
    cfg.write_text(f"teacher: {depth}\nworlds: [atlantis]\n")
    result = runner.invoke(app, ["distill", str(cfg)])
    assert result.exit_code == 2 and "worlds[0]" in result.output and "atlantis" in result.output
    cfg.write_text(f"teacher: {depth}\nrounds: 0\n")
    result = runner.invoke(app, ["distill", str(cfg)])
    assert result.exit_code == 2 and "rounds" in result.output
    result = runner.invoke(app, ["distill", str(cfg), "--set", "round=2"])
    assert result.exit_code == 2 and "round: unknown key" in result.output


def test_co_teachers_label_with_the_median_of_the_teachers_actions(tmp_path):
    """Three teachers (seeds of one recipe): each label is the component-wise median of their three actions on the
    same privileged observation; a co-teacher of another observation, or one beside the expert, is refused."""
    from depthnav.errors import CheckpointError
    from depthnav.rl.distill import _load_teacher, _teacher

    files = [str(save_policy(tmp_path / f"t{seed}.pt", "ranges", seed)) for seed in range(3)]
    config = DistillConfig(teacher=files[0], co_teachers=tuple(files[1:]), worlds=("maze",))
    teacher = _teacher(config, _load_teacher(config))
    obs = np.random.default_rng(0).random(35).astype(np.float32)

    class Env:
        def privileged_obs(self):
            return obs

    actions = np.stack([load_policy(Path(f))[0].act_one(obs) for f in files])
    assert not np.allclose(actions[0], actions[1])  # the seeds differ, so the median is a real vote
    assert teacher.act(Env()) == pytest.approx(np.median(actions, axis=0))
    other = str(save_policy(tmp_path / "other.pt", "ranges", 3, history=2))
    mixed = replace(config, co_teachers=(other,))
    with pytest.raises(CheckpointError, match="co_teachers must share it"):
        _teacher(mixed, _load_teacher(mixed))
    reverse = str(save_policy(tmp_path / "reverse.pt", "ranges", 4, task=TaskConfig(v_min=-0.1)))
    geared = replace(config, co_teachers=(reverse,))
    with pytest.raises(CheckpointError, match="task.v_min"):
        _teacher(geared, _load_teacher(geared))
    with pytest.raises(Invalid, match="policy teacher"):
        DistillConfig(teacher="expert", co_teachers=(files[1],))


def test_turn_noise_perturbs_the_driving_and_is_checked(tmp_path):
    """DART: with turn_noise the executed turn rate drifts from the driver's, so a round visits other states
    (the labels are still the teacher's action on each); off, collection is unchanged and deterministic."""
    from depthnav.rl.distill import _collect, _load_teacher

    teacher_path = save_policy(tmp_path / "teacher.pt", "ranges")
    base = DistillConfig(teacher=str(teacher_path), worlds=("maze",), sim="fast", network=NetworkConfig(fc1=32, fc2=32))
    torch.manual_seed(0)
    student = ActorCritic(base.network, (1, 27, 64), base.task.v_max, base.task.w_max)
    state = {"shape": (1, 27, 64), "weights": student.state_dict()}
    payload = _load_teacher(base)
    frames = {noise: _collect((replace(base, turn_noise=noise), payload, state, 1.0, 7, 60))[0] for noise in (0.0, 0.5)}
    assert np.array_equal(frames[0.0], _collect((base, payload, state, 1.0, 7, 60))[0])
    assert not np.array_equal(frames[0.0], frames[0.5])
    cfg = tmp_path / "s.yaml"
    cfg.write_text(f"teacher: {teacher_path}\nturn_noise: -0.1\n")
    result = runner.invoke(app, ["distill", str(cfg)])
    assert result.exit_code == 2 and "turn_noise" in result.output


def test_keyframe_weights_follow_the_labels_departure_from_the_previous_command():
    planes = np.array([[0.5, 0.0], [0.5, 0.0], [0.0, 0.0]], np.float32)  # the last frame starts an episode
    obs = np.concatenate([np.zeros((3, 1, 4, 4)), np.broadcast_to(planes[:, :, None, None], (3, 2, 4, 4))], 1)
    target = torch.tensor([[0.5, 0.0], [0.0, 1.0], [0.9, 0.5]])
    assert keyframe_weights(obs.astype(np.float16), target, 0.0) is None
    assert keyframe_weights(obs.astype(np.float16), target, 10.0).tolist() == pytest.approx([1.0, 1 + 10 * 1.25, 1.0])
    # slowdown: only the speed's drop counts (the second frame stops from half speed: 0.5^2; a speed-up weighs 1)
    assert keyframe_weights(obs.astype(np.float16), target, 10.0, "slowdown").tolist() == pytest.approx([1.0, 3.5, 1.0])
    faster = torch.tensor([[1.0, 0.0], [1.0, 1.0], [0.9, 0.5]])
    assert keyframe_weights(obs.astype(np.float16), faster, 10.0, "slowdown").tolist() == pytest.approx([1.0, 1.0, 1.0])
    with pytest.raises(Invalid, match="action_planes"):
        DistillConfig(teacher="t.pt", keyframe_weight=50)


def test_keyframe_weighting_moves_the_fit_towards_the_rare_frames_where_the_teacher_turns():
    """Every frame looks the same (noise, a straight previous command); 1 label in 32 is a hard turn. The plain fit
    settles near the mean turn (0.45 / 32); with keyframe_weight 50 a turn frame weighs 1 + 50 x 0.9^2, so the
    weighted optimum is 16 x 41.5 x 0.45 / (16 x 41.5 + 496) = 0.26 rad/s."""
    rng = np.random.default_rng(0)
    n = 512
    turn = np.arange(n) % 32 == 0
    obs = np.concatenate([rng.normal(0, 0.01, (n, 1, 27, 64)), np.full((n, 1, 27, 64), 0.5),
                          np.zeros((n, 1, 27, 64))], 1).astype(np.float16)
    actions = np.stack([np.full(n, 0.11), np.where(turn, 0.45, 0.0)], 1).astype(np.float32)
    mean_turn = {weight: float(fitted_turns(obs, actions, keyframe_weight=weight).mean()) for weight in (0.0, 50.0)}
    assert mean_turn[0.0] == pytest.approx(0.45 / 32, abs=0.03)
    assert mean_turn[50.0] == pytest.approx(16 * 41.5 * 0.45 / (16 * 41.5 + 496), abs=0.05)


def test_a_pointgoal_students_stored_config_keeps_the_teachers_goal_and_memory():
    """What the student's checkpoint says it sees (its validation and eval build their env from it) is what the
    collection env gave it: the goal encoding, the trail and the goal map with its sectors."""

    from depthnav.config.distill import DistillConfig
    from depthnav.config.schema import ObservationConfig, TaskConfig
    from depthnav.envs.spec import EnvSpec

    from types import SimpleNamespace

    from depthnav.rl.distill import _env

    teacher_obs = ObservationConfig(kind="ranges", range_encoding="inverse_depth", goal_range_m=12.0, trail_sectors=4,
                                    goal_map_lookahead_m=1.5, goal_map_sectors=8)
    task = TaskConfig(kind="pointgoal")
    config = DistillConfig(teacher="x.pt", task=task, action_planes=True, worlds=("unseen",), sim="fast",
                           goal_map_mixed_step=0.1, goal_map_align=True)
    stored = config.student_run_config(teacher_obs).observation
    assert stored.kind == "depth" and stored.action_planes and stored.goal_map_mixed_step == 0.1 and stored.goal_map_align
    for key in ("goal_range_m", "trail_sectors", "goal_map_lookahead_m", "goal_map_sectors"):
        assert getattr(stored, key) == getattr(teacher_obs, key), key
    collected = _env(config, "unseen", SimpleNamespace(observation=teacher_obs, privileged=True), train=False)
    evaluated = EnvSpec("unseen", task=task, observation=stored, sim="fast").make()
    assert collected.observation_space.shape == evaluated.observation_space.shape == (1 + 2 + 3 + 4 + 8, 27, 64)
    assert collected.frame_mapper.mixed_step == evaluated.frame_mapper.mixed_step == 0.1  # the map the labels read
    assert collected.aligner is not None and evaluated.aligner is not None  # and the pose both read
    collected.close()
    evaluated.close()
    with pytest.raises(Invalid, match="needs task.kind pointgoal") as raised:  # a roamer has no goal map to align on
        DistillConfig(teacher="x.pt", goal_map_align=True)
    assert raised.value.key == "goal_map_align"


def test_collection_behind_the_stop_drives_the_students_steps_through_it(tmp_path):
    """collect_behind_stop: a student that drives straight on at full speed into the maze's walls is turned in place
    by its safety stop while collecting (the previous command's planes show the stop's turns), and its rounds meet
    fewer collisions; without it, collection drives the raw command. The flag needs a stop."""
    from depthnav.config.schema import SafetyConfig
    from depthnav.rl.distill import _collect, _load_teacher

    teacher_path = save_policy(tmp_path / "teacher.pt", "ranges")
    base = DistillConfig(teacher=str(teacher_path), worlds=("maze",), sim="fast", network=NetworkConfig(fc1=32, fc2=32),
                         action_planes=True, safety=SafetyConfig(stop_m=0.4))
    student = ActorCritic(base.network, (3, 27, 64), base.task.v_max, base.task.w_max)
    with torch.no_grad():  # straight on at full speed whatever it sees
        student.actor_head.weight.zero_()
        student.actor_head.bias[:2] = torch.tensor([10.0, 0.0])
    state = {"shape": (3, 27, 64), "weights": student.state_dict()}
    payload = _load_teacher(base)
    runs = {flag: _collect((replace(base, collect_behind_stop=flag), payload, state, 0.0, 7, 600)) for flag in (False, True)}
    turn_planes = {flag: np.abs(obs[:, 2, 0, 0].astype(np.float32)) for flag, (obs, _, _) in runs.items()}
    assert turn_planes[False].max() < 0.01  # the raw student never turns
    assert turn_planes[True].max() > 0.99  # the stop turns it in place at full rate
    assert runs[True][2]["collisions"] < runs[False][2]["collisions"]
    with pytest.raises(Invalid, match="needs the student.s stop"):
        DistillConfig(teacher=str(teacher_path), collect_behind_stop=True)


def test_drive_clean_drives_on_evaluations_frames_and_stores_them_with_the_training_noise(tmp_path):
    """drive_clean: the collection env's frames (what the student, its stop and its goal map act on) are as smooth as
    with the pipeline's noise off, and the frames stored for the fit are as rough as without drive_clean."""
    from depthnav.config.schema import PreprocessConfig
    from depthnav.rl.distill import _collect, _env, _load_teacher, _teacher

    teacher_path = save_policy(tmp_path / "teacher.pt", "ranges")
    base = DistillConfig(teacher=str(teacher_path), worlds=("maze",), sim="fast", network=NetworkConfig(fc1=32, fc2=32))
    student = ActorCritic(base.network, (1, 27, 64), base.task.v_max, base.task.w_max)
    state = {"shape": (1, 27, 64), "weights": student.state_dict()}
    payload = _load_teacher(base)

    def roughness(frames: np.ndarray) -> float:  # the pixel noise: mean step between neighbouring columns
        return float(np.mean(np.abs(np.diff(frames.astype(np.float32), axis=-1))))

    noiseless = replace(base, preprocess=PreprocessConfig(noise=False))
    stored = {name: _collect((config, payload, state, 0.5, 7, 80))[0]
              for name, config in (("noisy", base), ("clean", replace(base, drive_clean=True)), ("none", noiseless))}
    assert roughness(stored["clean"]) == pytest.approx(roughness(stored["noisy"]), rel=0.15)
    assert roughness(stored["clean"]) > 3 * roughness(stored["none"])
    driven = {}
    for name, config in (("noisy", base), ("clean", replace(base, drive_clean=True))):
        env = _env(config, "maze", _teacher(config, payload), train=True)
        driven[name] = roughness(env.reset(seed=3)[0])
        env.close()
    assert driven["clean"] < driven["noisy"] / 3


def test_a_student_drives_its_teachers_reverse_gear(tmp_path):
    """A teacher with a reverse gear (task.v_min < 0) labels reverses: its student's actions span the same range,
    whatever the student's file says, and the stored config carries it to eval and export."""
    teacher = save_policy(tmp_path / "teacher.pt", "ranges", task=TaskConfig(v_min=-0.1))
    with torch.no_grad():
        raw = ckpt.load(teacher)
        raw["policy"]["actor_head.bias"][0] = -3.0  # the teacher reverses (v ~ -0.1 m/s) nearly everywhere
        ckpt.save(teacher, raw)
    config = DistillConfig(teacher=str(teacher), worlds=("maze",), rounds=1, frames_per_round=120, epochs=60,
                           validation_episodes=1, validation_time_s=2, workers=1, network=NetworkConfig(fc1=32, fc2=32))
    distill(config, tmp_path / "run", False, lambda row: None)
    student, stored, _ = load_policy(tmp_path / "run" / "student.pt")
    assert stored.task.v_min == -0.1
    frames = torch.rand(20, *student.input_shape)
    assert (student.act(frames, deterministic=True)[0][:, 0] < -0.02).all()  # it learnt to reverse as labelled
