"""A run's curves as PNG: the learning curve of a PPO stage (the paper's Figures 6 and 7) and the DAgger rounds.
Matplotlib runs headless (Agg); each file is written under a temporary name and moved into place."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..files import save_figure  # noqa: E402


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over up to `window` values (same length as the input)."""
    if len(values) == 0:
        return values
    cumsum = np.cumsum(np.insert(values.astype(np.float64), 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(0, idx - window)
    return (cumsum[idx] - cumsum[lo]) / (idx - lo)


def episode_returns(metrics_csv: Path, stage: str) -> np.ndarray:
    with open(metrics_csv, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["kind"] == "episode" and r["stage"] == stage]
    return np.array([float(r["return"]) for r in rows])


def learning_curve(metrics_csv: Path, stage: str, world: str, out: Path, window: int = 50) -> None:
    """Return per episode and its smoothed trend for one stage."""
    returns = episode_returns(metrics_csv, stage)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    episodes = np.arange(1, len(returns) + 1)
    ax.plot(episodes, returns, color="tab:blue", alpha=0.3, lw=0.8, label="return per episode")
    ax.plot(episodes, moving_average(returns, window), color="tab:blue", lw=2, label=f"mean of last {window}")
    ax.set_xlabel("episode")
    ax.set_ylabel("return")
    ax.set_title(f"stage '{stage}' (world {world}): {len(returns)} episodes")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    _save(fig, out)


def distill_curve(rows: list[dict], out: Path) -> None:
    """DAgger rounds: imitation loss and validation success / collision rates."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6), dpi=110)
    r = [row["round"] for row in rows]
    a.plot(r, [row["loss"] for row in rows], "o-")
    a.set_xlabel("DAgger round")
    a.set_ylabel("imitation loss (last epoch)")
    a.set_yscale("log")
    b.plot(r, [row["val_success"] for row in rows], "o-", color="tab:green", label="success")
    b.plot(r, [row["val_collision"] for row in rows], "o-", color="tab:red", label="collision")
    b.set_xlabel("DAgger round")
    b.set_ylabel(f"validation rate ({rows[0].get('val_episodes', '')} episodes)")
    b.set_ylim(0, 1)
    b.legend()
    _save(fig, out)


def _save(fig, out: Path) -> None:
    """Write the figure atomically (files.py): a failed write leaves the old PNG."""
    fig.tight_layout()
    try:
        save_figure(fig, out)
    finally:
        plt.close(fig)
