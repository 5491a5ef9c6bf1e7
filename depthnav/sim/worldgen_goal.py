"""Layouts for pointgoal worlds (`procedural:goal-train`, `goal-validation`, `goal-test`): the places a roamer
could never be promised and a goal-seeker must handle. Every free cell is both spawn and goal floor; the episode
draws its spawn, then a goal at a shortest-path distance in `task.goal_geodesic_m` (envs/env.py).

Families (``GeneratorConfig.goal_families``):
- ``branches``: a corridor with turns and 2-4 side branches that end in dead ends.
- ``aisles``: a hall crossed by 2-4 shelf rows (warehouse aisles), open at the ends and sometimes in the middle:
  several routes between two points, islands to lap.
- ``rooms``: a corridor with 2-4 rooms beside it, each entered by one door 0.8-1.0 m wide.
- ``hall`` and ``loop``: the roam families (an open hall with clutter; a ring round an island).
Corridors get the roam generator's narrow passages (``narrow_prob``), and obstacles of the four classes come at its
density, so squeezes beside obstacles happen; solvability asks that all the free floor, shrunk from walls and
obstacles, stays one connected piece.
"""

from __future__ import annotations

import math

import numpy as np

from ..config.schema import GeneratorConfig
from .layouts import CELL_M, _Canvas, _hall, _loop, _narrow, _rect_gap, _route_points, _width

SHELF_M = (0.4, 0.6)  # shelf row depth
DOOR_M = (0.8, 1.0)


def _place(points: list[tuple[float, float]], widths: list[float], extra: float
           ) -> tuple[_Canvas, list[tuple[float, float]]]:
    """A canvas holding the points with `extra` metres round them, and the points moved into it."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    margin = max(widths) / 2 + extra
    ox, oy = margin - min(xs), margin - min(ys)
    canvas = _Canvas(max(xs) - min(xs) + 2 * margin, max(ys) - min(ys) + 2 * margin)
    return canvas, [(x + ox, y + oy) for x, y in points]


def _branches(cfg: GeneratorConfig, rng: np.random.Generator) -> _Canvas:
    pts = _route_points(cfg, rng, int(rng.integers(1, 4)))
    legs = list(zip(pts[:-1], pts[1:]))
    widths = [_width(cfg, rng) for _ in legs]
    stubs = []  # (start, end, width) of each side branch
    for _ in range(int(rng.integers(2, 5))):
        for _attempt in range(20):
            i = int(rng.integers(len(legs)))
            (x0, y0), (x1, y1) = legs[i]
            f = rng.uniform(0.25, 0.75)
            base = (x0 + f * (x1 - x0), y0 + f * (y1 - y0))
            length = rng.uniform(1.5, 4.0)
            horizontal = y0 == y1
            side = 1 if rng.random() < 0.5 else -1
            end = (base[0], base[1] + side * length) if horizontal else (base[0] + side * length, base[1])
            width = _width(cfg, rng)
            others = [leg for k, leg in enumerate(legs) if k != i] + [(s, e) for s, e, _ in stubs]
            if all(_rect_gap((base, end), other) >= 1.5 + width for other in others):
                stubs.append((base, end, width))
                break
    everything = pts + [e for _, e, _ in stubs]
    canvas, moved = _place(everything, widths + [w for *_, w in stubs], 0.4)
    shift = (moved[0][0] - everything[0][0], moved[0][1] - everything[0][1])
    at = lambda p: (p[0] + shift[0], p[1] + shift[1])  # noqa: E731
    for (a, b), w in zip(legs, widths):
        canvas.segment(at(a), at(b), w)
    for a, b, w in stubs:
        canvas.segment(at(a), at(b), w)
    if rng.random() < cfg.narrow_prob:
        i = int(rng.integers(len(legs)))
        length = min(rng.uniform(0.4, 1.0), 0.5 * math.dist(*legs[i]) - max(widths))
        if length > 0.2:
            canvas.pinch(at(legs[i][0]), at(legs[i][1]), widths[i], _narrow(cfg, rng), length)
    return canvas


def _aisles(cfg: GeneratorConfig, rng: np.random.Generator) -> _Canvas:
    rows = int(rng.integers(2, 5))
    aisles = [_width(cfg, rng) for _ in range(rows + 1)]
    depths = [float(rng.uniform(*SHELF_M)) for _ in range(rows)]
    b = sum(aisles) + sum(depths)
    a = rng.uniform(max(6.0, cfg.size_m[0]), max(6.0, cfg.size_m[1]))
    canvas = _Canvas(a, b)
    canvas.rect(canvas.free, 0, 0, a, b)
    y = aisles[0]
    for depth, aisle in zip(depths, aisles[1:]):
        ends = [_width(cfg, rng), _width(cfg, rng)]  # the cross aisles at both ends of the row
        canvas.rect(canvas.free, ends[0], y, a - ends[1], y + depth, False)
        if rng.random() < 0.4:  # a gap in the middle of the row: one more route
            mid, gap = rng.uniform(0.35, 0.65) * a, _width(cfg, rng)
            canvas.rect(canvas.free, mid - gap / 2, y, mid + gap / 2, y + depth)
        y += depth + aisle
    return canvas


def _rooms(cfg: GeneratorConfig, rng: np.random.Generator) -> _Canvas:
    width = _width(cfg, rng)
    length = rng.uniform(max(6.0, cfg.size_m[0]), max(6.0, cfg.size_m[1]))
    sides = [float(rng.uniform(2.4, 4.0)) for _ in range(int(rng.integers(2, 5)))]
    wall = 2 * CELL_M  # between a room and the corridor
    deepest = max(sides)
    canvas = _Canvas(length, width + 2 * (wall + deepest))
    cy = wall + deepest + width / 2  # the corridor runs along x in the middle
    canvas.segment((0.0, cy), (length, cy), width)
    x = rng.uniform(0.2, 1.0)
    for k, side in enumerate(sides):
        if x + side > length:
            break
        north = k % 2 == 0 if rng.random() < 0.7 else k % 2 == 1
        y0 = cy + width / 2 + wall if north else cy - width / 2 - wall - side
        canvas.rect(canvas.free, x, y0, x + side, y0 + side)
        door = float(rng.uniform(*DOOR_M))
        dx = rng.uniform(x + 0.3, x + side - door - 0.3)
        canvas.rect(canvas.free, dx, min(y0, cy), dx + door, max(y0 + side, cy) if not north else y0 + 0.01)
        if not north:
            canvas.rect(canvas.free, dx, y0 + side - 0.01, dx + door, cy)
        x += side + rng.uniform(0.6, 2.0)
    return canvas


FAMILY_LAYOUTS = {"branches": _branches, "aisles": _aisles, "rooms": _rooms, "hall": _hall, "loop": _loop}


def layout(cfg: GeneratorConfig, rng: np.random.Generator, family: str) -> _Canvas:
    """The family's canvas with every free cell spawn and goal floor."""
    canvas = FAMILY_LAYOUTS[family](cfg, rng)
    canvas.spawn[:] = canvas.free
    canvas.goal[:] = canvas.free
    return canvas
