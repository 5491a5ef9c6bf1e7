"""PNG figures of worlds and evaluation episodes: maps from above, trajectories. Matplotlib runs headless (Agg).
A run's own curves (learning curve, DAgger rounds) are rl/curves.py."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..files import save_figure  # noqa: E402


OUTCOME_COLOURS = {"success": "tab:green", "collision": "tab:red", "timeout": "tab:orange", "missed": "tab:purple"}


def draw_map(ax, world) -> None:
    """The world from above: walls and obstacles (as placed now) dark, goal region green."""
    from ..sim.worlds import MAP_RES_M

    occ = world.occupancy
    h, w = occ.shape
    ax.imshow(1 - occ, cmap="gray", origin="lower", extent=(0, w * MAP_RES_M, 0, h * MAP_RES_M), vmin=-0.3, vmax=1)
    cell = world.spec.cell_m
    for r, row in enumerate(world.rows):
        for c, ch in enumerate(row):
            if ch == "G":
                ax.add_patch(plt.Rectangle((c * cell, world.cell_y(r) - cell / 2), cell, cell, color="tab:green",
                                           alpha=0.25, lw=0))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def trajectories_png(world_name: str, results, out: Path, title: str, grid: int = 12) -> None:
    """Trajectories over the map; for a procedural split, the first `grid` episodes, each on its own world."""
    from ..sim.quiet_pybullet import p as pb

    from ..config.world_names import split_of
    from ..sim.worldgen import generate
    from ..sim.worlds import World, load_world_spec
    from ..config.schema import GeneratorConfig

    split = split_of(world_name)
    client = pb.connect(pb.DIRECT)
    try:
        if split is None:
            return trajectories(World(load_world_spec(world_name), client), results, out, title)
        shown = results[:grid]
        cols = 4
        fig, axes = plt.subplots(-(-len(shown) // cols), cols, figsize=(16, 3.6 * -(-len(shown) // cols)), dpi=90,
                                 squeeze=False)
        for ax, r in zip(axes.flat, shown):
            draw_map(ax, World(generate(GeneratorConfig(), split, r.seed), client))
            xy = np.array(r.trajectory)
            ax.plot(xy[:, 0], xy[:, 1], color=OUTCOME_COLOURS[r.outcome], lw=1.2)
            ax.plot(xy[0, 0], xy[0, 1], "o", color="tab:blue", ms=3)
            _draw_goal(ax, r)
            ax.set_title(f"world {r.seed}: {r.outcome}" + (f" ({r.hit_class})" if r.hit_class else ""), fontsize=9)
            pb.resetSimulation(physicsClientId=client)
        for ax in list(axes.flat)[len(shown):]:
            ax.axis("off")
        fig.suptitle(title)
        fig.tight_layout()
        save_figure(fig, out)
        plt.close(fig)
    finally:
        pb.disconnect(client)


def worlds_png(names: list[str], out: Path, indices: list[int] | None = None) -> None:
    """A picture of worlds from above: hand-written by name, or procedural:<split> worlds at `indices`."""
    from ..sim.quiet_pybullet import p as pb

    from ..config.schema import GeneratorConfig
    from ..config.world_names import split_of
    from ..sim.worldgen import generate
    from ..sim.worlds import World, load_world_spec

    specs = []
    for name in names:
        split = split_of(name)
        specs += [generate(GeneratorConfig(), split, i) for i in (indices or [0])] if split else [load_world_spec(name)]
    cols = min(4, len(specs))
    rows = -(-len(specs) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.6 * rows), dpi=90, squeeze=False)
    client = pb.connect(pb.DIRECT)
    try:
        for ax, spec in zip(axes.flat, specs):
            world = World(spec, client)
            draw_map(ax, world)
            for r, row in enumerate(world.rows):  # spawn cells, and dark / reflective wall cells
                for c, ch in enumerate(row):
                    colour = {"S": "tab:blue", "D": "black", "R": "tab:cyan"}.get(ch)
                    if colour:
                        ax.add_patch(plt.Rectangle((c * spec.cell_m, world.cell_y(r) - spec.cell_m / 2), spec.cell_m,
                                                   spec.cell_m, color=colour, alpha=0.15 if ch == "S" else 0.9, lw=0))
            ax.set_title(f"{spec.name}\n{spec.description}", fontsize=8)
            pb.resetSimulation(physicsClientId=client)
    finally:
        pb.disconnect(client)
    for ax in list(axes.flat)[len(specs):]:
        ax.axis("off")
    fig.tight_layout()
    save_figure(fig, out)
    plt.close(fig)


def _draw_goal(ax, result) -> None:
    """A pointgoal episode's goal: a star, with a line from the spawn."""
    if result.goal is not None:
        ax.plot(*result.goal, "*", color="gold", ms=9, markeredgecolor="black", markeredgewidth=0.5)
        ax.plot([result.trajectory[0][0], result.goal[0]], [result.trajectory[0][1], result.goal[1]], ":",
                color="gray", lw=0.6)


def trajectories(world, results, out: Path, title: str) -> None:
    """Every episode's path, coloured by outcome, over the map (obstacles at the file's positions)."""
    world.place_obstacles(None)
    fig, ax = plt.subplots(figsize=(8, 6.5), dpi=110)
    draw_map(ax, world)
    for r in results:
        xy = np.array(r.trajectory)
        ax.plot(xy[:, 0], xy[:, 1], color=OUTCOME_COLOURS[r.outcome], lw=0.8, alpha=0.6)
        ax.plot(xy[0, 0], xy[0, 1], "o", color="tab:blue", ms=2)
        _draw_goal(ax, r)
        if r.outcome == "collision":
            ax.plot(xy[-1, 0], xy[-1, 1], "x", color="tab:red", ms=5)
    handles = [plt.Line2D([], [], color=c, label=k) for k, c in OUTCOME_COLOURS.items()]
    ax.legend(handles=handles, loc="upper right", fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    save_figure(fig, out)
    plt.close(fig)
