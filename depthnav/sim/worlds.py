"""Worlds are data (worlds/*.yaml); this module turns one into PyBullet bodies and a 2-D map.

A world is an ASCII grid (``#`` wall, ``D`` dark wall, ``R`` reflective wall, ``.`` free floor,
``S`` free floor where episodes may spawn, ``G`` free floor of the goal region) plus a list of
obstacles of the paper's four classes. Row 0 of the grid is the north edge (largest y); cell (r, c)
covers x in [c, c+1) * cell_m. Obstacles with ``jitter_m`` move uniformly within that radius each
episode, drawn from the episode's seed. No reward logic lives here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Literal

import cv2
import numpy as np
from .quiet_pybullet import p

from ..errors import ConfigError
from ..config.strictyaml import build, check, load_yaml
from ..config.world_names import resolve_world

OBSTACLE_CLASSES = ("person", "cabinet", "box", "brick")
WALL = "wall"
MAP_RES_M = 0.05  # resolution of the 2-D occupancy map (planner, spawn checks, plots)

# Footprint (width x depth) and height in metres of each class; a person is a 0.5 m wide cylinder.
OBSTACLE_SIZES: dict[str, tuple[float, float, float]] = {
    "person": (0.5, 0.5, 1.7),
    "cabinet": (0.6, 0.45, 1.2),
    "box": (0.4, 0.4, 0.35),
    "brick": (0.3, 0.15, 0.1),
}
COLOURS = {
    "person": (0.85, 0.55, 0.4, 1), "cabinet": (0.5, 0.5, 0.55, 1), "box": (0.75, 0.6, 0.35, 1),
    "brick": (0.7, 0.25, 0.2, 1), "normal": (0.8, 0.8, 0.8, 1), "dark": (0.05, 0.05, 0.05, 1),
    "reflective": (0.95, 0.95, 1.0, 1),
}
GRID_CHARS = {"#": "normal", "D": "dark", "R": "reflective"}
FREE_CHARS = set(".SG")


@dataclass(frozen=True)
class ObstacleSpec:
    kind: Literal["person", "cabinet", "box", "brick"]
    at: tuple[float, float]
    yaw_deg: float = 0.0
    jitter_m: float = 0.0
    surface: Literal["normal", "dark", "reflective"] = "normal"
    scale: float = 1.0  # size factor of the class's footprint and height (generated worlds vary it +-20%)

    def __post_init__(self) -> None:
        check(0 <= self.jitter_m <= 2, "jitter_m", f"must be in [0, 2] m, got {self.jitter_m}")
        check(0.5 <= self.scale <= 1.5, "scale", f"must be in [0.5, 1.5], got {self.scale}")

    @property
    def size(self) -> tuple[float, float, float]:
        """(width, depth, height) in metres."""
        return tuple(self.scale * q for q in OBSTACLE_SIZES[self.kind])  # type: ignore[return-value]


@dataclass(frozen=True)
class WorldSpec:
    name: str
    grid: str
    description: str = ""
    cell_m: float = 0.25
    wall_height_m: float = 2.0
    obstacles: tuple[ObstacleSpec, ...] = field(default_factory=tuple)
    # pointgoal episodes: the goal points to draw from (x, y in metres); none: the centres of the G cells
    goals: tuple[tuple[float, float], ...] = ()
    # a pointgoal world (worldgen_goal.py): every free cell is spawn and goal floor, so the grid needs no S or G
    open_floor: bool = False

    def __post_init__(self) -> None:
        check(0.05 <= self.cell_m <= 2, "cell_m", f"must be in [0.05, 2] m, got {self.cell_m}")
        check(self.wall_height_m > 0, "wall_height_m", f"must be > 0, got {self.wall_height_m}")
        rows = self.rows
        check(len(rows) >= 3, "grid", "needs at least 3 rows")
        check(len({len(r) for r in rows}) == 1, "grid", "all rows must have the same length")
        bad = set("".join(rows)) - set(GRID_CHARS) - FREE_CHARS
        check(not bad, "grid", f"unknown characters {sorted(bad)} (known: # D R . S G)")
        check(self.open_floor or "S" in self.grid, "grid", "needs at least one spawn cell 'S'")
        check(self.open_floor or "G" in self.grid, "grid", "needs at least one goal cell 'G'")
        width, height = self.size_m
        for i, ob in enumerate(self.obstacles):
            check(0 <= ob.at[0] <= width and 0 <= ob.at[1] <= height, f"obstacles[{i}].at",
                  f"must lie inside the {width} x {height} m grid, got {list(ob.at)}")
        for i, (x, y) in enumerate(self.goals):
            r, c = self.cell_at(x, y)
            check(0 <= r < len(rows) and 0 <= c < len(rows[0]) and rows[r][c] in FREE_CHARS, f"goals[{i}]",
                  f"must lie on free floor inside the {width} x {height} m grid, got {[x, y]}")

    @property
    def rows(self) -> list[str]:
        return [r for r in self.grid.strip("\n").splitlines() if r.strip()]

    def cell_at(self, x: float, y: float) -> tuple[int, int]:
        """The grid cell (row, column) holding the point (x, y) m: row 0 is the north edge, y runs north."""
        return len(self.rows) - 1 - int(y // self.cell_m), int(x // self.cell_m)

    @property
    def size_m(self) -> tuple[float, float]:
        rows = self.rows
        return len(rows[0]) * self.cell_m, len(rows) * self.cell_m


def load_world_spec(name_or_path: str | Path) -> WorldSpec:
    path = resolve_world(name_or_path)
    return build(WorldSpec, load_yaml(path), path)


def _wall_boxes(rows: list[str]) -> list[tuple[int, int, int, int, str]]:
    """Merge wall cells into few rectangles (row0, col0, row1, col1 inclusive, surface): fewer bodies, faster renders."""
    taken = np.zeros((len(rows), len(rows[0])), bool)
    boxes = []
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch not in GRID_CHARS or taken[r, c]:
                continue
            c1 = c
            while c1 + 1 < len(row) and row[c1 + 1] == ch and not taken[r, c1 + 1]:
                c1 += 1
            r1 = r
            while r1 + 1 < len(rows) and all(rows[r1 + 1][k] == ch and not taken[r1 + 1, k] for k in range(c, c1 + 1)):
                r1 += 1
            taken[r : r1 + 1, c : c1 + 1] = True
            boxes.append((r, c, r1, c1, GRID_CHARS[ch]))
    return boxes


def footprint_polygon(ob: ObstacleSpec, x: float, y: float, yaw: float, inflate: float = 0.0) -> np.ndarray:
    """Corners (N x 2, metres) of an obstacle's footprint, grown by inflate."""
    w, d, _ = ob.size
    if ob.kind == "person":
        angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        r = w / 2 + inflate
        return np.stack([x + r * np.cos(angles), y + r * np.sin(angles)], 1)
    hx, hy = w / 2 + inflate, d / 2 + inflate
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    return local @ rot.T + np.array([x, y])


def wall_map(rows: list[str], cell_m: float) -> np.ndarray:
    """uint8 map of the grid's walls at MAP_RES_M (row = y / MAP_RES_M: row 0 is y = 0, the south edge)."""
    cells = np.array([[ch in GRID_CHARS for ch in row] for row in rows], np.uint8)[::-1]
    k = int(round(cell_m / MAP_RES_M))
    return np.kron(cells, np.ones((k, k), np.uint8))


def occupancy_grid(walls: np.ndarray, obstacles: tuple[ObstacleSpec, ...], poses: list[tuple[float, float, float]],
                   inflate_m: float, obstacle_inflate_m: float | None = None) -> np.ndarray:
    """Walls grown by inflate_m plus obstacle footprints at `poses` grown by obstacle_inflate_m (default the same)."""
    grid = walls.copy()
    if inflate_m > 0:
        k = 2 * int(math.ceil(inflate_m / MAP_RES_M)) + 1
        grid = cv2.dilate(grid, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    grow = inflate_m if obstacle_inflate_m is None else obstacle_inflate_m
    for ob, (x, y, yaw) in zip(obstacles, poses):
        poly = footprint_polygon(ob, x, y, yaw, grow) / MAP_RES_M
        cv2.fillPoly(grid, [np.round(poly).astype(np.int32)], 1)
    return grid


def clearance_map(occ: np.ndarray) -> np.ndarray:
    """Metres from each pixel of an occupancy map to its nearest occupied pixel (0 on occupied ones)."""
    return cv2.distanceTransform((1 - occ).astype(np.uint8), cv2.DIST_L2, 5) * MAP_RES_M


class World:
    """A world built into one PyBullet client: wall and obstacle bodies, classes, surfaces, 2-D map.

    With client None (the fast backend, which ray casts and decides contact from the spec) no PyBullet body is made:
    the ids are numbered as PyBullet numbers a fresh simulation's bodies (the floor 0, the walls, then the obstacles),
    so body_class and a contact's body mean the same on both backends."""

    def __init__(self, spec: WorldSpec, client: int | None):
        self.spec = spec
        self.client = client
        self.rows = spec.rows
        self.width_m, self.height_m = spec.size_m
        self.body_class: dict[int, str] = {}
        self.body_surface: dict[int, str] = {}
        self._bodies = 0
        self.floor = self._body(self._floor)
        for r0, c0, r1, c1, surface in _wall_boxes(self.rows):
            x0, x1 = c0 * spec.cell_m, (c1 + 1) * spec.cell_m
            y1, y0 = self.cell_y(r0) + spec.cell_m / 2, self.cell_y(r1) - spec.cell_m / 2
            half = [(x1 - x0) / 2, (y1 - y0) / 2, spec.wall_height_m / 2]
            body = self._body(lambda: self._box(half, [(x0 + x1) / 2, (y0 + y1) / 2, half[2]], COLOURS[surface]))
            self.body_class[body] = WALL
            self.body_surface[body] = surface
        self.obstacle_bodies: list[int] = []
        for ob in spec.obstacles:
            body = self._body(lambda: self._obstacle(ob))
            self.body_class[body] = ob.kind
            self.body_surface[body] = ob.surface
            self.obstacle_bodies.append(body)
        self.poses: list[tuple[float, float, float]] = []
        self.static_map = wall_map(self.rows, spec.cell_m)
        self.place_obstacles(None)
        spawn = FREE_CHARS if spec.open_floor else {"S"}
        self.spawn_cells = [(r, c) for r, row in enumerate(self.rows) for c, ch in enumerate(row) if ch in spawn]
        # goal cells indexed [y // cell_m, x // cell_m]: the grid's rows south first, as the maps are
        goal = FREE_CHARS if spec.open_floor else {"G"}
        self.goal_cells = np.array([[ch in goal for ch in row] for row in self.rows[::-1]], bool)
        self.goal_point: tuple[float, float, float] | None = None  # pointgoal: (x, y, radius) replaces the G cells
        self.special_surface_bodies = [b for b, s in self.body_surface.items() if s != "normal"]

    def _body(self, make: Callable[[], int]) -> int:
        """make() in the PyBullet client; without one, the id PyBullet would have given."""
        self._bodies += 1
        return self._bodies - 1 if self.client is None else make()

    def _floor(self) -> int:
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=self.client)
        plane_vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[self.width_m / 2, self.height_m / 2, 0.001],
                                        rgbaColor=[0.45, 0.45, 0.42, 1], physicsClientId=self.client)
        return p.createMultiBody(0, plane, plane_vis, basePosition=[self.width_m / 2, self.height_m / 2, 0],
                                 physicsClientId=self.client)

    def _obstacle(self, ob: ObstacleSpec) -> int:
        w, d, h = ob.size
        if ob.kind == "person":
            col = p.createCollisionShape(p.GEOM_CYLINDER, radius=w / 2, height=h, physicsClientId=self.client)
            vis = p.createVisualShape(p.GEOM_CYLINDER, radius=w / 2, length=h, rgbaColor=COLOURS["person"],
                                      physicsClientId=self.client)
            return p.createMultiBody(0, col, vis, basePosition=[ob.at[0], ob.at[1], h / 2], physicsClientId=self.client)
        colour = COLOURS[ob.surface] if ob.surface != "normal" else COLOURS[ob.kind]
        return self._box([w / 2, d / 2, h / 2], [ob.at[0], ob.at[1], h / 2], colour)

    def _box(self, half: list[float], pos: list[float], colour: tuple) -> int:
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=colour, physicsClientId=self.client)
        return p.createMultiBody(0, col, vis, basePosition=pos, physicsClientId=self.client)

    def struck(self, body: int) -> tuple[str, str]:
        """What a collision with `body` reports: its class and surface (a wall's for an id the world did not make)."""
        return self.body_class.get(body, WALL), self.body_surface.get(body, "normal")

    def cell_y(self, row: int) -> float:
        """Centre y of grid row `row` (row 0 is the north edge)."""
        return (len(self.rows) - 1 - row + 0.5) * self.spec.cell_m


    def place_obstacles(self, rng: np.random.Generator | None) -> None:
        """Move jittered obstacles for a new episode (rng None: the file's positions)."""
        poses = []
        for ob in self.spec.obstacles:
            x, y, yaw = ob.at[0], ob.at[1], math.radians(ob.yaw_deg)
            if rng is not None and ob.jitter_m > 0:
                radius, angle = ob.jitter_m * math.sqrt(rng.random()), rng.random() * 2 * math.pi
                x, y = x + radius * math.cos(angle), y + radius * math.sin(angle)
                yaw += rng.uniform(-0.5, 0.5)
            poses.append((x, y, yaw))
        self.set_poses(poses)

    def set_poses(self, poses: list[tuple[float, float, float]]) -> None:
        """Put every obstacle at (x, y, yaw) and redo the occupancy map."""
        self.poses = [tuple(q) for q in poses]
        if self.client is not None:  # the fast backend reads the poses themselves
            for ob, body, (x, y, yaw) in zip(self.spec.obstacles, self.obstacle_bodies, self.poses):
                p.resetBasePositionAndOrientation(body, [x, y, ob.size[2] / 2],
                                                  p.getQuaternionFromEuler([0, 0, yaw]), physicsClientId=self.client)
        self.occupancy = self.occupancy_map(0.0)

    def occupancy_map(self, inflate_m: float) -> np.ndarray:
        """uint8 map (row = y / MAP_RES_M, col = x / MAP_RES_M), 1 = occupied, grown by inflate_m."""
        return occupancy_grid(self.static_map, self.spec.obstacles, self.poses, inflate_m)

    def goal_distance(self, inflate_m: float, coarsen: int = 2) -> tuple[np.ndarray, float]:
        """Shortest-path distance (m) to the goal region over the map grown by inflate_m, on a grid `coarsen`
        times coarser than the map (inf where unreachable); returns the grid and its cell size."""
        return self.distance_field(lambda res, shape: self.goal_mask(res, shape), inflate_m, coarsen)

    def distance_from(self, x: float, y: float, inflate_m: float, coarsen: int = 2) -> tuple[np.ndarray, float]:
        """Shortest-path distance (m) from the point (x, y), as goal_distance measures it."""
        def at(res: float, shape: tuple[int, int]) -> np.ndarray:
            mask = np.zeros(shape, bool)
            mask[min(int(y / res), shape[0] - 1), min(int(x / res), shape[1] - 1)] = True
            return mask

        return self.distance_field(at, inflate_m, coarsen)

    def distance_field(self, targets, inflate_m: float, coarsen: int) -> tuple[np.ndarray, float]:
        """Shortest-path distance to the cells targets(res, shape) marks, over the grown map made coarser."""
        from skimage.graph import MCP_Geometric

        occ = self.occupancy_map(inflate_m)
        h, w = (occ.shape[0] // coarsen) * coarsen, (occ.shape[1] // coarsen) * coarsen
        blocked = occ[:h, :w].reshape(h // coarsen, coarsen, w // coarsen, coarsen).max(axis=(1, 3)) > 0
        res = MAP_RES_M * coarsen
        goal = [tuple(rc) for rc in np.argwhere(targets(res, blocked.shape) & ~blocked)]
        if not goal:
            return np.full(blocked.shape, np.inf, np.float32), res
        costs, _ = MCP_Geometric(np.where(blocked, np.inf, 1.0)).find_costs(goal)
        return (costs * res).astype(np.float32), res

    def is_free(self, x: float, y: float, clearance_m: float) -> bool:
        """True when a disc of radius clearance_m at (x, y) touches nothing on the map."""
        rows, cols = self.occupancy.shape
        r = int(math.ceil(clearance_m / MAP_RES_M))
        ci, ri = int(x / MAP_RES_M), int(y / MAP_RES_M)
        if ri - r < 0 or ci - r < 0 or ri + r >= rows or ci + r >= cols:
            return False
        patch = self.occupancy[ri - r : ri + r + 1, ci - r : ci + r + 1]
        yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
        return not np.any(patch[(xx**2 + yy**2) <= r * r])

    def sample_spawn(self, rng: np.random.Generator, clearance_m: float) -> tuple[float, float, float]:
        """Random pose in a spawn cell, clear of every wall and obstacle by clearance_m."""
        cell = self.spec.cell_m
        for _ in range(1000):
            r, c = self.spawn_cells[rng.integers(len(self.spawn_cells))]
            x = (c + rng.random()) * cell
            y = self.cell_y(r) + (rng.random() - 0.5) * cell
            yaw = rng.uniform(-math.pi, math.pi)
            if self.is_free(x, y, clearance_m):
                return x, y, yaw
        raise ConfigError(f"world '{self.spec.name}': no spawn cell is {clearance_m} m clear of obstacles")

    def set_goal_point(self, x: float, y: float, radius_m: float) -> None:
        """Pointgoal: the goal region becomes the disk of radius_m round (x, y) for in_goal, goal_distance, the
        planner and the expert."""
        self.goal_point = (float(x), float(y), float(radius_m))

    def goal_points(self) -> list[tuple[float, float]]:
        """Where a pointgoal episode's goal may be: the spec's goals, else the centres of the G cells."""
        if self.spec.goals:
            return [tuple(g) for g in self.spec.goals]
        rows, cols = np.nonzero(self.goal_cells)
        return [((c + 0.5) * self.spec.cell_m, (r + 0.5) * self.spec.cell_m) for r, c in zip(rows, cols)]

    def goal_mask(self, res: float, shape: tuple[int, int]) -> np.ndarray:
        """The goal region on a map of `res` metre cells (row = y / res): the cells whose centre is in_goal,
        computed for all cells at once (a per-cell in_goal call cost ~45 ms a reset)."""
        y = (np.arange(shape[0]) + 0.5) * res
        x = (np.arange(shape[1]) + 0.5) * res
        if self.goal_point is not None:
            gx, gy, radius = self.goal_point
            return (x[None, :] - gx) ** 2 + (y[:, None] - gy) ** 2 <= radius ** 2
        rr, cc = np.meshgrid((y // self.spec.cell_m).astype(int), (x // self.spec.cell_m).astype(int), indexing="ij")
        inside = (rr < self.goal_cells.shape[0]) & (cc < self.goal_cells.shape[1])
        mask = np.zeros(shape, bool)
        mask[inside] = self.goal_cells[rr[inside], cc[inside]]
        return mask

    def in_goal(self, x: float, y: float) -> bool:
        if self.goal_point is not None:
            gx, gy, radius = self.goal_point
            return (x - gx) ** 2 + (y - gy) ** 2 <= radius ** 2
        row, col = int(y // self.spec.cell_m), int(x // self.spec.cell_m)
        rows, cols = self.goal_cells.shape
        return 0 <= row < rows and 0 <= col < cols and bool(self.goal_cells[row, col])
