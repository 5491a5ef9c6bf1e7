"""Seeded procedural worlds in the hand-written worlds' format (a WorldSpec), so env, eval, planner and plots work unchanged.

Families (``GeneratorConfig.families``):
- ``loop``: a ring corridor round a rectangular or L-shaped island (so it turns both ways), legs of
  different widths; spawns on the south leg, the goal across the north leg: both ways round lead there.
- ``route``: one corridor from the spawn to the goal with left and right turns, wall lengths varied, and
  with ``jog_prob`` per long leg a jog (an S-bend: the leg steps 0.6-1.6 m sideways halfway along).
- ``rooms``: a route that passes through two or three rooms (2.4-4 m squares).
- ``hall``: one open hall with scattered obstacles; spawns along the west wall, the goal along the east.
The policy has no goal input, so every layout is one without side branches: a policy that keeps
driving without a collision gets to the goal (a figure-eight has no such goal cell, so it is not a
family; the hand-written maze is one).

Widths are drawn from ``width_m``; with ``narrow_prob`` a corridor gets a 0.4-1 m long passage of
``narrow_width_m``. Obstacles of the four classes come at ``obstacles_per_10m2`` of free floor, at random
places and yaws (free-standing or against walls), sizes scaled 0.8-1.2; wall runs and obstacles are
dark or reflective at the given rates. Solvability: the free floor shrunk by 0.25 m from walls and
0.3 m from obstacles (a 0.6 m passage beside every obstacle) connects every spawn cell to the goal;
an obstacle that breaks it is drawn again, and the count of redraws goes into the description.

Splits: world ``index`` of split ``train``/``validation``/``test`` is drawn from
SeedSequence([SPLIT_ID, index]), three disjoint streams. In eval, episode seed s uses world s of its
split, so every policy meets the same worlds.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..config.schema import GeneratorConfig
from ..config.world_names import SPLITS, is_pointgoal_split
from ..errors import ConfigError
from . import worldgen_goal
from .layouts import CELL_M, _Canvas, _hall, _loop, _narrow, _rect_gap, _route_points, _width
from .worlds import MAP_RES_M, OBSTACLE_CLASSES, ObstacleSpec, WorldSpec, occupancy_grid, wall_map

WALL_GAP_M = 0.25  # solvability: free floor shrunk this much from walls ...
OBSTACLE_GAP_M = 0.3  # ... and this much from obstacles (0.6 m passage beside each)
CLASS_WEIGHTS = (0.25, 0.2, 0.3, 0.25)  # person, cabinet, box, brick


def world_rng(split: str, index: int, stream: int = 0) -> np.random.Generator:
    """World `index`'s random stream; a later generator feature draws from its own `stream`, so the
    worlds that do not use it stay the same."""
    if int(index) < 0:
        raise ConfigError(f"procedural:{split} world index {index}: indices start at 0")
    key = [SPLITS[split], int(index)] + ([stream] if stream else [])
    return np.random.default_rng(np.random.SeedSequence(key))


# -- layout ----------------------------------------------------------------------------------------------
def _jogs(pts: list[tuple[float, float]], prob: float, rng: np.random.Generator) -> list[tuple[float, float]]:
    """With `prob` per leg of >= 3.5 m, step the leg sideways halfway along (the rest of the route moves with
    it); a jog that brings two legs within 3 m of each other is left out, unless both are among the jog's
    three legs and their neighbours (there a wide corridor may merge round the bend: no side branch)."""
    out = list(pts)
    i = 0
    while i < len(out) - 1:
        (x0, y0), (x1, y1) = out[i], out[i + 1]
        length = math.dist(out[i], out[i + 1])
        if length >= 3.5 and rng.random() < prob:
            ux, uy = (x1 - x0) / length, (y1 - y0) / length
            side = rng.uniform(0.6, 1.6) * (1 if rng.random() < 0.5 else -1)
            f = rng.uniform(0.4, 0.6) * length
            a = (x0 + ux * f, y0 + uy * f)
            b = (a[0] - uy * side, a[1] + ux * side)
            trial = out[: i + 1] + [a, b] + [(x - uy * side, y + ux * side) for x, y in out[i + 1 :]]
            legs = list(zip(trial[:-1], trial[1:]))
            near = range(i - 1, i + 4)
            if all(_rect_gap(legs[j], legs[k]) >= 3.0 for j in range(len(legs)) for k in range(j + 2, len(legs))
                   if not (j in near and k in near)):
                out = trial
                i += 2
        i += 1
    return out


def _route(cfg: GeneratorConfig, rng: np.random.Generator, rooms: bool = False,
           jog_rng: np.random.Generator | None = None) -> _Canvas:
    pts = _route_points(cfg, rng, int(rng.integers(2, 6)))
    if jog_rng is not None:
        pts = _jogs(pts, cfg.jog_prob, jog_rng)
    widths = [_width(cfg, rng) for _ in pts[1:]]
    room_sides = {}
    if rooms:
        inner = list(range(1, len(pts) - 1)) or [0]
        for i in rng.choice(inner, size=min(len(inner), int(rng.integers(2, 4))), replace=False):
            room_sides[int(i)] = rng.uniform(2.4, 4.0)
    margin = max(widths + [0.0]) / 2 + max(room_sides.values(), default=0.0) / 2
    xs, ys = [q[0] for q in pts], [q[1] for q in pts]
    ox, oy = margin - min(xs), margin - min(ys)
    pts = [(x + ox, y + oy) for x, y in pts]
    canvas = _Canvas(max(xs) - min(xs) + 2 * margin, max(ys) - min(ys) + 2 * margin)
    edges = list(zip(pts[:-1], pts[1:]))
    for (p0, p1), w in zip(edges, widths):
        canvas.segment(p0, p1, w)
    for i, side in room_sides.items():
        x, y = pts[i]
        canvas.rect(canvas.free, x - side / 2, y - side / 2, x + side / 2, y + side / 2)
    if rng.random() < cfg.narrow_prob and len(edges) > 2:
        i = int(rng.integers(1, len(edges) - 1))
        length = min(rng.uniform(0.4, 1.0), 0.5 * math.dist(*edges[i]) - max(widths))
        if length > 0.2:
            canvas.pinch(*edges[i], widths[i], _narrow(cfg, rng), length)
    for (p0, p1), w, mask in ((edges[0], widths[0], canvas.spawn), (edges[-1][::-1], widths[-1], canvas.goal)):
        # the spawn strip: the first 1.2 m of the first leg; the goal: the last 0.8 m of the last leg
        reach = 1.2 if mask is canvas.spawn else 0.8
        ux, uy = np.sign(p1[0] - p0[0]), np.sign(p1[1] - p0[1])
        ex, ey = p0[0] + ux * reach, p0[1] + uy * reach
        sx, sy = p0[0] - ux * w / 2, p0[1] - uy * w / 2
        canvas.rect(mask, min(sx, ex) - (w / 2 if ux == 0 else 0), min(sy, ey) - (w / 2 if uy == 0 else 0),
                    max(sx, ex) + (w / 2 if ux == 0 else 0), max(sy, ey) + (w / 2 if uy == 0 else 0))
    return canvas


# -- surfaces, obstacles, solvability -------------------------------------------------------------------
def _surfaces(canvas: _Canvas, cfg: GeneratorConfig, rng: np.random.Generator) -> np.ndarray:
    """Grid chars (y up): walls, with runs of dark and reflective cells on faces that border the floor."""
    chars = np.where(canvas.free, ".", "#").astype("<U1")
    chars[canvas.spawn & canvas.free] = "S"
    chars[canvas.goal & canvas.free] = "G"
    wall = ~canvas.free
    padded = np.pad(canvas.free, 1)
    face = wall & (padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:])
    faces = np.argwhere(face)
    for char, rate in (("D", cfg.dark_wall_rate), ("R", cfg.reflective_wall_rate)):
        todo = int(round(rate * len(faces)))
        while todo > 0 and len(faces):
            r, c = faces[rng.integers(len(faces))]
            run = int(rng.integers(4, 11))
            horizontal = face[r, max(0, c - 1) : c + 2].sum() >= face[max(0, r - 1) : r + 2, c].sum()
            for k in range(run):
                rr, cc = (r, c + k) if horizontal else (r + k, c)
                if rr < canvas.h and cc < canvas.w and face[rr, cc]:
                    chars[rr, cc] = char
                    todo -= 1
    return chars


def _solvable(walls: np.ndarray, obstacles: list[ObstacleSpec], spawn: np.ndarray, goal: np.ndarray,
              one_piece: bool = False) -> bool:
    """Every spawn cell connects to the goal on the shrunk floor; one_piece (pointgoal worlds, where every free cell
    is both): the whole shrunk floor is one connected piece."""
    occ = occupancy_grid(walls, tuple(obstacles), [(o.at[0], o.at[1], math.radians(o.yaw_deg)) for o in obstacles],
                         WALL_GAP_M, OBSTACLE_GAP_M)
    _, labels = cv2.connectedComponents((occ == 0).astype(np.uint8), connectivity=8)
    goal_labels = set(np.unique(labels[goal & (occ == 0)])) - {0}
    spawn_labels = set(np.unique(labels[spawn & (occ == 0)])) - {0}
    return bool(goal_labels) and bool(spawn_labels) and spawn_labels <= goal_labels and (
        not one_piece or len(spawn_labels) == 1)


def _obstacles(canvas: _Canvas, rows: list[str], cfg: GeneratorConfig, rng: np.random.Generator,
               family: str, pointgoal: bool = False) -> tuple[list[ObstacleSpec], int]:
    k = int(round(CELL_M / MAP_RES_M))
    walls = wall_map(rows, CELL_M)
    up = lambda m: np.kron(m, np.ones((k, k), bool))  # noqa: E731 - cells (y up) to map pixels
    spawn_px, goal_px = up(canvas.spawn & canvas.free), up(canvas.goal & canvas.free)
    keep_clear = np.zeros_like(canvas.free) if pointgoal else cv2.dilate(  # roam: none near the spawn and goal strips
        (canvas.spawn | canvas.goal).astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    candidates = np.argwhere(canvas.free & ~keep_clear)
    area = canvas.free.sum() * CELL_M * CELL_M
    density = cfg.obstacles_per_10m2 * (1.5 if family == "hall" else 1.0)
    wanted = int(rng.poisson(density * area / 10.0))
    placed: list[ObstacleSpec] = []
    redraws = 0
    for _ in range(wanted):
        for _attempt in range(10):
            if not len(candidates):
                break
            r, c = candidates[rng.integers(len(candidates))]
            x = (c + rng.random()) * CELL_M
            y = (r + rng.random()) * CELL_M
            kind = str(rng.choice(OBSTACLE_CLASSES, p=CLASS_WEIGHTS))
            u = rng.random()
            surface = "dark" if u < cfg.dark_obstacle_rate else (
                "reflective" if u < cfg.dark_obstacle_rate + cfg.reflective_obstacle_rate else "normal")
            if kind == "person":
                surface = "normal"  # people are cylinders in the world's skin colour
            ob = ObstacleSpec(kind=kind, at=(float(x), float(y)), yaw_deg=float(rng.uniform(-180, 180)),
                              surface=surface, scale=float(rng.uniform(0.8, 1.2)))
            if _solvable(walls, placed + [ob], spawn_px, goal_px, one_piece=pointgoal):
                placed.append(ob)
                break
            redraws += 1
    return placed, redraws


def generate(cfg: GeneratorConfig, split: str, index: int) -> WorldSpec:
    """World `index` of a split: the same spec for the same (config, split, index), on every machine."""
    rng = world_rng(split, index)
    if is_pointgoal_split(split):  # every free cell spawn and goal floor; the episode picks the pair
        family = str(rng.choice(cfg.goal_families))
        canvas = worldgen_goal.layout(cfg, rng, family)
    else:
        family = str(rng.choice(cfg.families))
        canvas = {"loop": _loop, "route": lambda c, g: _route(c, g, jog_rng=world_rng(split, index, stream=1)),
                  "hall": _hall, "rooms": lambda c, g: _route(c, g, rooms=True)}[family](cfg, rng)
    chars = _surfaces(canvas, cfg, rng)
    if is_pointgoal_split(split):
        chars[(chars == "S") | (chars == "G")] = "."  # open floor: the spec says every free cell is both
    rows = ["".join(row) for row in chars[::-1]]  # row 0 is the north edge
    obstacles, redraws = _obstacles(canvas, rows, cfg, rng, family, pointgoal=is_pointgoal_split(split))
    return WorldSpec(name=f"procedural-{split}-{index}", grid="\n".join(rows), cell_m=CELL_M,
                     description=f"{family}; {len(obstacles)} obstacles; {redraws} obstacle redraws for solvability",
                     obstacles=tuple(obstacles), open_floor=is_pointgoal_split(split))
