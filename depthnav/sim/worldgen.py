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
from ..config.world_names import SPLITS
from ..errors import ConfigError
from .worlds import MAP_RES_M, OBSTACLE_CLASSES, ObstacleSpec, WorldSpec, occupancy_grid, wall_map

CELL_M = 0.2  # finer than the hand-written 0.25 m, so widths from 0.6 m come in 0.2 m steps
BORDER_CELLS = 2  # 0.4 m of wall round the layout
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
class _Canvas:
    """Free / spawn / goal masks in cells (x right, y up) with a wall border."""

    def __init__(self, width_m: float, height_m: float):
        self.w = int(math.ceil(width_m / CELL_M)) + 2 * BORDER_CELLS
        self.h = int(math.ceil(height_m / CELL_M)) + 2 * BORDER_CELLS
        self.free = np.zeros((self.h, self.w), bool)
        self.spawn = np.zeros_like(self.free)
        self.goal = np.zeros_like(self.free)

    def cells(self, x0: float, y0: float, x1: float, y1: float) -> tuple[slice, slice]:
        """Cell slices of the rectangle [x0, x1] x [y0, y1] (metres from the layout's origin)."""
        lo_x, hi_x = sorted((x0, x1))
        lo_y, hi_y = sorted((y0, y1))
        c0 = max(0, BORDER_CELLS + int(round(lo_x / CELL_M)))
        c1 = min(self.w - BORDER_CELLS, BORDER_CELLS + int(round(hi_x / CELL_M)))
        r0 = max(0, BORDER_CELLS + int(round(lo_y / CELL_M)))
        r1 = min(self.h - BORDER_CELLS, BORDER_CELLS + int(round(hi_y / CELL_M)))
        return slice(r0, r1), slice(c0, c1)

    def rect(self, mask: np.ndarray, x0: float, y0: float, x1: float, y1: float, value: bool = True) -> None:
        mask[self.cells(x0, y0, x1, y1)] = value

    def segment(self, a: tuple[float, float], b: tuple[float, float], width: float) -> None:
        """Carve a straight corridor from a to b (axis-aligned), its ends extended to fill the corners."""
        h = width / 2
        self.rect(self.free, min(a[0], b[0]) - h, min(a[1], b[1]) - h, max(a[0], b[0]) + h, max(a[1], b[1]) + h)

    def pinch(self, a: tuple[float, float], b: tuple[float, float], width: float, narrow: float, length: float) -> None:
        """Walls on both sides of the middle of corridor a-b, leaving a passage `narrow` wide and `length` long."""
        mx, my = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
        h, n, l = width / 2 + CELL_M, narrow / 2, length / 2
        if a[1] == b[1]:  # along x
            self.rect(self.free, mx - l, my - h, mx + l, my - n, False)
            self.rect(self.free, mx - l, my + n, mx + l, my + h, False)
        else:
            self.rect(self.free, mx - h, my - l, mx - n, my + l, False)
            self.rect(self.free, mx + n, my - l, mx + h, my + l, False)


def _on_grid(lo: float, hi: float, rng: np.random.Generator) -> float:
    """A width in [lo, hi], on the 0.2 m cell grid where the range holds a grid value."""
    w = round(rng.uniform(lo, hi) / CELL_M) * CELL_M
    return float(min(hi, max(lo, w)))


def _width(cfg: GeneratorConfig, rng: np.random.Generator) -> float:
    return _on_grid(*cfg.width_m, rng)


def _narrow(cfg: GeneratorConfig, rng: np.random.Generator) -> float:
    return _on_grid(*cfg.narrow_width_m, rng)


def _loop(cfg: GeneratorConfig, rng: np.random.Generator) -> _Canvas:
    widths = [_width(cfg, rng) for _ in range(6)]
    wmax = max(widths)
    a = rng.uniform(max(cfg.size_m[0], 2 * wmax + 2.0), max(cfg.size_m[1], 2 * wmax + 2.0))
    b = rng.uniform(max(cfg.size_m[0] * 0.7, 2 * wmax + 2.0), max(cfg.size_m[1] * 0.8, 2 * wmax + 2.0))
    o = wmax / 2  # keep the outer walls inside the canvas
    if rng.random() < 0.5 and a > 2 * wmax + 4 and b > 2 * wmax + 4:  # L-shaped island: the loop turns both ways
        a2, b1 = rng.uniform(wmax + 2, a - wmax - 1.5), rng.uniform(wmax + 2, b - wmax - 1.5)
        pts = [(o, o), (a + o, o), (a + o, b1 + o), (a2 + o, b1 + o), (a2 + o, b + o), (o, b + o)]
        goal_edge = 4
    else:
        pts = [(o, o), (a + o, o), (a + o, b + o), (o, b + o)]
        goal_edge = 2
    canvas = _Canvas(a + 2 * o, b + 2 * o)
    edges = list(zip(pts, pts[1:] + pts[:1]))
    for (p0, p1), w in zip(edges, widths):
        canvas.segment(p0, p1, w)
    if rng.random() < cfg.narrow_prob:  # a narrow passage on a leg that is neither spawn nor goal
        i = int(rng.choice([k for k in range(1, len(edges)) if k != goal_edge]))
        length = min(rng.uniform(0.4, 1.0), 0.5 * math.dist(*edges[i]) - wmax)
        if length > 0.2:
            canvas.pinch(*edges[i], widths[i], _narrow(cfg, rng), length)
    (x0, y0), (x1, _) = edges[0]
    third = (x1 - x0) / 3
    canvas.rect(canvas.spawn, x0 + third, y0 - widths[0] / 2, x1 - third, y0 + widths[0] / 2)
    (gx0, gy), (gx1, _) = edges[goal_edge]
    mid = (gx0 + gx1) / 2
    canvas.rect(canvas.goal, mid - 0.4, gy - widths[goal_edge] / 2, mid + 0.4, gy + widths[goal_edge] / 2)
    return canvas


def _route_points(cfg: GeneratorConfig, rng: np.random.Generator, turns: int) -> list[tuple[float, float]]:
    """A self-avoiding rectilinear walk with random left and right turns and leg lengths, inside size_m."""
    limit = cfg.size_m[1]
    for _ in range(50):
        pts, heading = [(0.0, 0.0)], int(rng.integers(4))
        ok = True
        for _ in range(turns + 1):
            length = rng.uniform(2.0, max(2.5, limit / 2))
            dx, dy = [(1, 0), (0, 1), (-1, 0), (0, -1)][heading]
            x, y = pts[-1][0] + dx * length, pts[-1][1] + dy * length
            xs, ys = [q[0] for q in pts] + [x], [q[1] for q in pts] + [y]
            if max(xs) - min(xs) > limit or max(ys) - min(ys) > limit or _crosses(pts, (x, y)):
                ok = False
                break
            pts.append((x, y))
            heading = (heading + (1 if rng.random() < 0.5 else -1)) % 4
        if ok:
            return pts
    return [(0.0, 0.0), (limit * 0.6, 0.0), (limit * 0.6, limit * 0.4)]


def _crosses(pts: list[tuple[float, float]], new: tuple[float, float], gap: float = 3.0) -> bool:
    """Does the leg pts[-1] -> new come within `gap` of any earlier leg (not the one it joins)?"""
    a = pts[-1]
    for p0, p1 in zip(pts[:-2], pts[1:-1]):
        if _rect_gap((a, new), (p0, p1)) < gap:
            return True
    return False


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


def _rect_gap(s: tuple, t: tuple) -> float:
    """Distance between two axis-aligned segments (as boxes)."""
    (ax0, ax1), (ay0, ay1) = sorted((s[0][0], s[1][0])), sorted((s[0][1], s[1][1]))
    (bx0, bx1), (by0, by1) = sorted((t[0][0], t[1][0])), sorted((t[0][1], t[1][1]))
    dx = max(0.0, bx0 - ax1, ax0 - bx1)
    dy = max(0.0, by0 - ay1, ay0 - by1)
    return math.hypot(dx, dy)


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


def _hall(cfg: GeneratorConfig, rng: np.random.Generator) -> _Canvas:
    a, b = rng.uniform(max(5.0, cfg.size_m[0]), max(5.0, cfg.size_m[1])), rng.uniform(4.0, max(4.0, cfg.size_m[1] * 0.7))
    canvas = _Canvas(a, b)
    canvas.rect(canvas.free, 0, 0, a, b)
    canvas.rect(canvas.spawn, 0.2, 0.4, 1.2, b - 0.4)
    canvas.rect(canvas.goal, a - 0.6, 0, a, b)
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


def _solvable(walls: np.ndarray, obstacles: list[ObstacleSpec], spawn: np.ndarray, goal: np.ndarray) -> bool:
    occ = occupancy_grid(walls, tuple(obstacles), [(o.at[0], o.at[1], math.radians(o.yaw_deg)) for o in obstacles],
                         WALL_GAP_M, OBSTACLE_GAP_M)
    _, labels = cv2.connectedComponents((occ == 0).astype(np.uint8), connectivity=8)
    goal_labels = set(np.unique(labels[goal & (occ == 0)])) - {0}
    spawn_labels = set(np.unique(labels[spawn & (occ == 0)])) - {0}
    return bool(goal_labels) and bool(spawn_labels) and spawn_labels <= goal_labels


def _obstacles(canvas: _Canvas, rows: list[str], cfg: GeneratorConfig, rng: np.random.Generator,
               family: str) -> tuple[list[ObstacleSpec], int]:
    k = int(round(CELL_M / MAP_RES_M))
    walls = wall_map(rows, CELL_M)
    up = lambda m: np.kron(m, np.ones((k, k), bool))  # noqa: E731 - cells (y up) to map pixels
    spawn_px, goal_px = up(canvas.spawn & canvas.free), up(canvas.goal & canvas.free)
    keep_clear = cv2.dilate((canvas.spawn | canvas.goal).astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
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
            if _solvable(walls, placed + [ob], spawn_px, goal_px):
                placed.append(ob)
                break
            redraws += 1
    return placed, redraws


def generate(cfg: GeneratorConfig, split: str, index: int) -> WorldSpec:
    """World `index` of a split: the same spec for the same (config, split, index), on every machine."""
    rng = world_rng(split, index)
    family = str(rng.choice(cfg.families))
    canvas = {"loop": _loop, "route": lambda c, g: _route(c, g, jog_rng=world_rng(split, index, stream=1)), "hall": _hall,
              "rooms": lambda c, g: _route(c, g, rooms=True)}[family](cfg, rng)
    chars = _surfaces(canvas, cfg, rng)
    rows = ["".join(row) for row in chars[::-1]]  # row 0 is the north edge
    obstacles, redraws = _obstacles(canvas, rows, cfg, rng, family)
    return WorldSpec(name=f"procedural-{split}-{index}", grid="\n".join(rows), cell_m=CELL_M,
                     description=f"{family}; {len(obstacles)} obstacles; {redraws} obstacle redraws for solvability",
                     obstacles=tuple(obstacles))
