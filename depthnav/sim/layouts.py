"""The floor plans shared by roam worlds (worldgen.py) and pointgoal worlds (worldgen_goal.py): a canvas of free,
spawn and goal cells on the 0.2 m grid, corridor widths, the route's polyline, and the loop and hall families."""

from __future__ import annotations

import math

import numpy as np

from ..config.schema import GeneratorConfig

CELL_M = 0.2  # finer than the hand-written 0.25 m, so widths from 0.6 m come in 0.2 m steps
BORDER_CELLS = 2  # 0.4 m of wall round the layout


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


def _rect_gap(s: tuple, t: tuple) -> float:
    """Distance between two axis-aligned segments (as boxes)."""
    (ax0, ax1), (ay0, ay1) = sorted((s[0][0], s[1][0])), sorted((s[0][1], s[1][1]))
    (bx0, bx1), (by0, by1) = sorted((t[0][0], t[1][0])), sorted((t[0][1], t[1][1]))
    dx = max(0.0, bx0 - ax1, ax0 - bx1)
    dy = max(0.0, by0 - ay1, ay0 - by1)
    return math.hypot(dx, dy)


def _hall(cfg: GeneratorConfig, rng: np.random.Generator) -> _Canvas:
    a, b = rng.uniform(max(5.0, cfg.size_m[0]), max(5.0, cfg.size_m[1])), rng.uniform(4.0, max(4.0, cfg.size_m[1] * 0.7))
    canvas = _Canvas(a, b)
    canvas.rect(canvas.free, 0, 0, a, b)
    canvas.rect(canvas.spawn, 0.2, 0.4, 1.2, b - 0.4)
    canvas.rect(canvas.goal, a - 0.6, 0, a, b)
    return canvas
