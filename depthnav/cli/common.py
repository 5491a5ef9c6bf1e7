"""What every command shares: the consoles, the one place errors become exit codes, option checks, the eval table.

Exit codes: 2 for bad input (one line, no traceback), 1 for a runtime failure (a dead worker, a failed write, a
diverged run, a ROS 2 peer that does not answer), 130 for Ctrl-C and 143 for SIGTERM, which every command handles
as it handles Ctrl-C (Slurm, Kubernetes, systemd and `timeout` send it before SIGKILL).
"""

from __future__ import annotations

import functools
import signal
import threading
from typing import Callable, Optional

import typer
from rich.console import Console

from ..errors import DepthnavError, Stalled, Terminated, TrainingDiverged, WorkerFailed, WriteFailed

console = Console()
err = Console(stderr=True, soft_wrap=True)  # one error, one line: never wrapped


def _on_sigterm(signum, frame) -> None:
    raise Terminated()


def stopped(exc: KeyboardInterrupt) -> tuple[str, int]:
    """What stopped the command and its exit code: Ctrl-C 130, SIGTERM 143."""
    return ("terminated (SIGTERM)", 143) if isinstance(exc, Terminated) else ("interrupted", 130)


def cli_errors(fn: Callable) -> Callable:
    """Turn library errors into one line and an exit code; SIGTERM becomes what Ctrl-C is."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, _on_sigterm)
            # a shell starts a background job with SIGINT ignored and Python keeps it so: a node started that way
            # (nohup, a launcher's child) ignored the SIGINT that ros2 launch and the tests stop it with
            signal.signal(signal.SIGINT, signal.default_int_handler)
            # past a file-size limit a write fails with EFBIG (a WriteFailed naming the file) instead of killing us
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        try:
            return fn(*args, **kwargs)
        except DepthnavError as exc:
            err.print(f"error: {exc}", markup=False, highlight=False)
            raise typer.Exit(2) from None
        except (TrainingDiverged, WorkerFailed, WriteFailed, Stalled) as exc:
            err.print(f"stopped: {exc}", markup=False, highlight=False)
            raise typer.Exit(1) from None
        except KeyboardInterrupt as exc:  # outside a training loop (which says more): nothing half-written to keep
            what, code = stopped(exc)
            err.print(what, highlight=False)
            raise typer.Exit(code) from None

    return wrapper


def check_sim(sim: str) -> None:
    """--sim names a simulation backend (envs/env.py SIMS)."""
    from ..envs.env import SIMS

    if sim not in SIMS:
        raise typer.BadParameter(f"expected {' or '.join(SIMS)}, got '{sim}'", param_hint="--sim")


def task_overrides(task: Optional[str], goal: Optional[str]) -> list[str]:
    """--task and --goal as the config overrides they are (task.kind, task.goal)."""
    out = []
    if task is not None:
        if task not in ("roam", "pointgoal"):
            raise typer.BadParameter(f"expected roam or pointgoal, got '{task}'", param_hint="--task")
        out.append(f"task.kind={task}")
    if goal is not None:
        try:
            x, y = (float(v) for v in goal.split(","))
        except ValueError:
            raise typer.BadParameter(f"expected X,Y in metres, got '{goal}'", param_hint="--goal") from None
        out += ([] if task else ["task.kind=pointgoal"]) + [f"task.goal=[{x}, {y}]"]
    return out


def print_report(report: dict) -> None:
    from rich.table import Table

    table = Table(title=f"{report['policy']} on {report['world']} ({report['episodes']} episodes)")
    table.add_column("metric")
    table.add_column("value", justify="right")
    lo, hi = report["success_ci95"]
    nav = report["mean_nav_time_s"]
    rows = [("success rate", f"{report['success_rate']:.1%} (95% CI {lo:.1%}-{hi:.1%})"),
            ("collision rate", f"{report['collision_rate']:.1%}"),
            ("collision-free survival", f"{report['survival_rate']:.1%}"),
            ("collisions by class", ", ".join(f"{k} {v}" for k, v in report["collisions_by_class"].items())),
            ("collisions by surface", ", ".join(f"{k} {v}" for k, v in report["collisions_by_surface"].items())),
            ("timeout rate", f"{report['timeout_rate']:.1%}"),
            *([("missed (stopped on its pose off the goal)", f"{report['missed_rate']:.1%}")]
              if report.get("missed_rate") else []),
            *([("SPL (mean shortest path)", f"{report['spl']:.3f} ({report['mean_geodesic_m']:.1f} m)")]
              if report.get("spl") is not None else []),
            ("mean navigation time (successes)", "n/a" if nav is None else f"{nav:.1f} s"),
            ("mean path length", f"{report['mean_path_length_m']:.2f} m"),
            ("mean |angular velocity|", f"{report['mean_abs_angular_velocity']:.3f} rad/s"),
            ("spin rate", f"{report['spin_rate']:.1%}"),
            ("decision time p50 / p99", f"{report['decision_ms_p50']:.3f} / {report['decision_ms_p99']:.3f} ms"),
            ("wall time", f"{report['wall_s']:.0f} s on {report['workers']} worker(s), "
                          f"{report['env_steps_per_s']:.0f} env steps/s ({report['sim']})"),
            ("checkpoint", str(report["checkpoint"]))]
    if report.get("by_family"):
        rows.insert(4, ("success by family", ", ".join(f"{f} {c['success']}/{sum(c.values())}"
                                                         for f, c in report["by_family"].items())))
    fail = report.get("failures") or {}
    if fail.get("collisions_turning_in_place") or fail.get("collisions_driving") or fail.get("collisions_reversing"):
        rows.insert(3, ("collisions driving / turning in place / reversing",
                        f"{fail['collisions_driving']} / {fail['collisions_turning_in_place']} / "
                        f"{fail.get('collisions_reversing', 0)}"))
    if "success_by_detour" in fail:
        left, after = fail["timeouts_by_remaining_m"], [k for k, _ in rows].index("timeout rate") + 1
        rows[after:after] = [
            ("timeouts by path left", f"<1.5 m {left['<1.5']}, 1.5-5 m {left['1.5-5']}, >=5 m {left['>=5']}"),
            ("success by detour (path / line)", ", ".join(f"{k} {v['success']}/{v['episodes']}"
                                                          for k, v in fail["success_by_detour"].items()))]
    stood = fail.get("failures_after_standing_still") or {}
    if any(stood.values()):
        rows.append(("failures after standing still >= 10 s",
                     f"collisions {stood['collision']}, timeouts {stood['timeout']}"))
    for k, v in rows:
        table.add_row(k, v)
    console.print(table)
