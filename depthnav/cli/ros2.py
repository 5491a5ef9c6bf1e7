"""`depthnav ros2 drive | sim | record`: the ROS 2 nodes (depthnav/ros2/). Options set the nodes' parameters;
anything after `--ros-args` goes to ROS (remappings, `-p name:=value`, a namespace)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import DepthnavError
from ..files import write_json
from .common import check_sim, cli_errors, console, print_report, task_overrides

ros2_app = typer.Typer(no_args_is_help=True, help="ROS 2 nodes over DDS: drive a robot with an export, the simulator as a node, record a bag.")
EXTRA = {"allow_extra_args": True, "ignore_unknown_options": True}


def _ros_args(ctx: typer.Context) -> list[str]:
    """What follows --ros-args; any other unknown argument is an error, not something ROS would silently drop."""
    if ctx.args and ctx.args[0] != "--ros-args":
        raise typer.BadParameter(f"unknown argument '{ctx.args[0]}' (ROS arguments go after --ros-args)")
    return list(ctx.args)


def _need_ros() -> None:
    import importlib

    try:
        for module in ("rclpy", "sensor_msgs.msg", "geometry_msgs.msg", "nav_msgs.msg", "std_srvs.srv", "rosbags"):
            importlib.import_module(module)
    except ImportError as exc:
        raise DepthnavError(f"ROS 2 is not installed here ({exc.name} missing): pip install '.[ros2]' "
                            "(rclpy and the message packages, from PyPI)") from None


@ros2_app.command(context_settings=EXTRA)
@cli_errors
def drive(
    ctx: typer.Context,
    export: Annotated[Path, typer.Option(help="export folder (depthnav export)")],
    image_topic: Annotated[str, typer.Option(help="depth image: 16UC1 mm or 32FC1 m")] = "/camera/depth/image_rect_raw",
    cmd_topic: Annotated[str, typer.Option(help="velocity command out")] = "cmd_vel",
    twist: Annotated[bool, typer.Option(help="plain Twist (Humble's TurtleBot3) instead of TwistStamped (Jazzy's)")] = False,
    watchdog: Annotated[float, typer.Option(min=0.01, help="seconds without a usable frame before commanding zero")] = 0.3,
    goal_topic: Annotated[str, typer.Option(help="pointgoal: the goal (PoseStamped, odometry frame)")] = "/goal_pose",
    odom_topic: Annotated[str, typer.Option(help="pointgoal: the pose (Odometry)")] = "/odom",
    status_topic: Annotated[str, typer.Option(help="JSON status: decision time, safety stop, refused frames")] = "~/status",
    status_hz: Annotated[float, typer.Option(min=0.1, help="status messages per second")] = 1.0,
    sim_time: Annotated[bool, typer.Option(help="use /clock (use_sim_time), as against `depthnav ros2 sim`")] = False,
) -> None:
    """Drive with an exported policy: depth image in, velocity command out, zero when frames stop and on exit."""
    _need_ros()
    ros_args = _ros_args(ctx)
    from ..runtime.deploy import read_contract
    from ..ros2.drive import DriveParams, run

    read_contract(export)  # a missing or foreign export: one line before ROS starts
    params = DriveParams(image_topic=image_topic, cmd_topic=cmd_topic, status_topic=status_topic,
                         goal_topic=goal_topic, odom_topic=odom_topic, watchdog_s=watchdog, twist=twist,
                         status_hz=status_hz)
    run(export, params, ros_args, sim_time)


@ros2_app.command(context_settings=EXTRA)
@cli_errors
def sim(
    ctx: typer.Context,
    world: Annotated[str, typer.Option(help="world name or YAML path")] = "unseen",
    checkpoint: Annotated[Optional[Path], typer.Option(help="the policy whose camera, task and pipeline the episodes use (default as eval)")] = None,
    episodes: Annotated[int, typer.Option(min=1, help="episodes (eval's: seed + i)")] = 3,
    seed: Annotated[int, typer.Option(help="episode i uses seed + i")] = 10_000,
    sim_: Annotated[str, typer.Option("--sim", help="pybullet (the reference) | fast")] = "pybullet",
    lockstep: Annotated[bool, typer.Option(help="step only when the frame's command came (sim time on /clock); else 10 Hz wall time")] = False,
    time_limit: Annotated[float, typer.Option("--time-limit", min=1.0, help="seconds per episode")] = 180.0,
    task: Annotated[Optional[str], typer.Option(help="roam | pointgoal; default: the policy's")] = None,
    image_topic: Annotated[str, typer.Option(help="the raw depth frame out (16UC1 mm)")] = "/camera/depth/image_rect_raw",
    cmd_topic: Annotated[str, typer.Option(help="velocity command in")] = "cmd_vel",
    twist: Annotated[bool, typer.Option(help="take plain Twist instead of TwistStamped")] = False,
    reset_service: Annotated[str, typer.Option(help="the driver's reset service, called before each episode ('' for none)")] = "/depthnav_drive/reset",
    command_timeout: Annotated[float, typer.Option(min=0.1, help="lockstep: seconds to wait for a frame's command")] = 10.0,
    json_path: Annotated[Optional[Path], typer.Option("--json", help="write eval's report as JSON")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", help="as eval's: e.g. camera.render=native for 640x360 frames")] = None,
) -> None:
    """The simulator as a ROS 2 node: frames, odometry and clock out, cmd_vel in, eval's episodes and report."""
    _need_ros()
    ros_args = _ros_args(ctx)
    import time

    import numpy as np

    from ..config.world_names import check_world
    from ..evaluation import evaluate as ev
    from ..rl.checkpoint import load_policy
    from ..ros2.sim import SimParams, run

    check_sim(sim_)
    check_world(world)
    source = checkpoint or ev.default_checkpoint(task=task)
    _, config, _ = load_policy(source)
    overrides = list(set_ or []) + task_overrides(task, None)
    if overrides:
        config = ev.override(config, overrides)
    spec = ev.eval_spec(config, world, time_limit, sim_)
    params = SimParams(image_topic=image_topic, cmd_topic=cmd_topic, twist=twist, reset_service=reset_service,
                       command_timeout_s=command_timeout)
    started = time.perf_counter()

    def ended(r) -> None:
        console.print(f"seed {r.seed}: {r.outcome} after {r.steps} steps ({r.path_length_m:.1f} m)", highlight=False)

    results, round_trip = run(spec, list(range(seed, seed + episodes)), params, lockstep, ros_args, ended)
    wall = time.perf_counter() - started
    ms = np.array(round_trip or [0.0])  # frame out to its command back: the driver's whole decision, and DDS
    report = ev.summarize(results, {"policy": "ros2", "checkpoint": str(source), "world": world, "seed": seed,
                                    "time_limit_s": time_limit, "stochastic": False, "sim": sim_, "task": spec.task.kind,
                                    "overrides": overrides, "lockstep": lockstep,
                                    "decision_ms_p50": float(np.median(ms)), "decision_ms_p99": float(np.percentile(ms, 99)),
                                    "wall_s": wall, "workers": 1,
                                    "env_steps_per_s": sum(r.steps for r in results) / wall})
    print_report(report)
    if json_path:
        write_json(json_path, {**report, "per_episode": ev.results_json(results)})


@ros2_app.command(context_settings=EXTRA)
@cli_errors
def record(
    ctx: typer.Context,
    out: Annotated[Path, typer.Option(help="a new rosbag2 folder")],
    topic: Annotated[str, typer.Option(help="the depth image topic")] = "/camera/depth/image_rect_raw",
    frames: Annotated[int, typer.Option(min=1, help="messages to record")] = 600,
    timeout: Annotated[float, typer.Option(min=0.1, help="stop after this many seconds without a message")] = 5.0,
    mcap: Annotated[bool, typer.Option(help="mcap storage instead of sqlite3")] = False,
) -> None:
    """Record a depth topic into a rosbag2, for `depthnav eval --replay BAG --export DIR`."""
    _need_ros()
    ros_args = _ros_args(ctx)
    from ..ros2.bag import record as run

    count = run(out, topic, frames, timeout, ros_args, mcap)
    console.print(f"recorded {count} frames of {topic} -> {out}", highlight=False)
