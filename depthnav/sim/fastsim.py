"""The fast simulation backend (`sim: fast`): depth by ray casting the world's primitives, contact by 2-D geometry.

The worlds are 2.5-D: walls are grid cells extruded to wall_height_m, obstacles are boxes (any yaw)
and vertical cylinders (people) standing on a flat floor. A general rasterizer (PyBullet's
TinyRenderer) is far more than that needs. Here each pixel's ray walks the wall grid cell by cell
(Amanatides & Woo 1987, exact for axis-aligned cells) and is tested against the few obstacles and
the floor, in numba-compiled loops; contact is the robot's rectangle against wall cells and obstacle
footprints (separating axes). Everything after the clean frame (sensor artefacts, the paper's
preprocessing, the depth rule) is the same code as on PyBullet.

PyBullet stays the reference: `FastCamera` and `FastRobot` are drop-in replacements for
camera.DepthCamera and robot.Robot inside the env, validated against them in tests/test_fastsim.py
(per-pixel depth, SSIM, contact verdicts) and by `depthnav ssim-check --sim fast`.

Geometry matches what PyBullet renders: the floor's visual top is at z = 1 mm (a 2 mm thick box), a
person is drawn as TinyRenderer draws its faceted cylinder (CYLINDER_VISUAL_SCALE), pixels are sampled
where TinyRenderer samples them, and a ray that hits nothing reads the far clip distance, as PyBullet's
z-buffer does.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..config.schema import CameraConfig
from .robot import LENGTH_M, WIDTH_M, Pose, integrate
from .worlds import GRID_CHARS, MAP_RES_M, WALL, World

TINYRENDERER_SAMPLE = (0.0, 1.0)  # where PyBullet's TinyRenderer samples pixel (i, j): column j, row i + 1 (below)


def sample_shift(camera: CameraConfig) -> tuple[float, float]:
    """Where a rendered frame's pixels were sampled, in output pixels right and down of their centres: a direct
    render without pixel_centres samples at TINYRENDERER_SAMPLE (PyBullet, and FastCamera matching it); a native
    render, resized tenfold, is off by a twentieth of a pixel: 0."""
    if camera.render != "direct" or camera.pixel_centres:
        return 0.0, 0.0
    return TINYRENDERER_SAMPLE[0] - 0.5, TINYRENDERER_SAMPLE[1] - 0.5

FLOOR_TOP_M = 0.001  # the floor body's visual box is 2 mm thick, centred on z = 0
BOX, CYLINDER = 0, 1
# TinyRenderer draws a cylinder as a convex hull of fewer facets than a round one: measured on the corridor
# world's people (150 poses), an exact cylinder of 0.98 r matches 99.8% of pixels to 1 cm, of r 99.3%.
# Contacts use the exact radius, as Bullet's collision cylinder is round.
CYLINDER_VISUAL_SCALE = 0.98


def _obstacle_table(world: World) -> np.ndarray:
    """One row per obstacle: kind, x, y, yaw, half width, half depth, height, special surface (0/1),
    cos yaw, sin yaw, footprint radius (for the rays' quick reject).
    Cached on the world until its obstacles move (World.set_poses assigns a new list)."""
    cached = getattr(world, "_fast_table", None)
    if cached is not None and cached[0] is world.poses:
        return cached[1]
    rows = []
    for ob, (x, y, yaw) in zip(world.spec.obstacles, world.poses):
        w, d, h = ob.size
        rows.append([CYLINDER if ob.kind == "person" else BOX, x, y, yaw, w / 2, d / 2, h, ob.surface != "normal",
                     math.cos(yaw), math.sin(yaw), math.hypot(w, d) / 2])
    table = np.array(rows, np.float64).reshape(-1, 11)
    world._fast_table = (world.poses, table)
    return table


def _wall_grids(world: World) -> tuple[np.ndarray, np.ndarray]:
    """Wall cells (row = y / cell, south first) and their special-surface flag; cached on the world, as the
    camera is rebuilt every episode under sensor randomization and the robot shares the grid."""
    cached = getattr(world, "_fast_walls", None)
    if cached is None:
        rows = world.rows[::-1]
        wall = np.array([[ch in GRID_CHARS for ch in row] for row in rows], np.bool_)
        special = np.array([[ch in GRID_CHARS and GRID_CHARS[ch] != "normal" for ch in row] for row in rows], np.bool_)
        cached = world._fast_walls = (wall, special)
    return cached


class FastCamera:
    """Ray-cast depth from the camera mount; the same interface as camera.DepthCamera."""

    def __init__(self, camera: CameraConfig, world: World, size: tuple[int, int]):
        self.config = camera
        self.world = world
        self.width, self.height = size
        self.wall, self.wall_special = _wall_grids(world)
        # mask value 1 marks a dark or reflective surface; apply_artefacts drops holes where mask is in `special`
        self.special = np.array([1], np.int32) if (self.wall_special.any() or
                                                   any(o.surface != "normal" for o in world.spec.obstacles)) \
            else np.zeros(0, np.int32)
        # PyBullet's projection (vertical FOV and aspect). TinyRenderer samples pixel (i, j) at x = j, y = i + 1
        # (image rows downward), not at the pixel centre: measured, 99.9% of pixels agree to 1 mm this way
        # against 58% with centres (j + 0.5, i + 0.5)
        tan_v = math.tan(math.radians(camera.vfov_deg) / 2)
        tan_h = tan_v * self.width / self.height
        col, row = (0.5, 0.5) if camera.pixel_centres else TINYRENDERER_SAMPLE  # camera.pixel_centres: at the centres
        self.u = (2 * (np.arange(self.width) + col) / self.width - 1) * tan_h  # right
        self.v = (1 - 2 * (np.arange(self.height) + row) / self.height) * tan_v  # up
        self.cull = True  # test each column's rays only against the obstacles its fan of rays can reach (False: all)

    def render(self, pose: Pose) -> tuple[np.ndarray, np.ndarray | None]:
        """Clean planar depth (H x W float32, metres) and the special-surface mask (None without such surfaces)."""
        cfg = self.config
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        eye = np.array([pose.x + cfg.mount_forward_m * c, pose.y + cfg.mount_forward_m * s, cfg.mount_height_m])
        tilt = math.radians(cfg.tilt_deg)
        ct, st = math.cos(tilt), math.sin(tilt)
        forward = np.array([c * ct, s * ct, -st])
        right = np.array([s, -c, 0.0])
        up = np.array([c * st, s * st, ct])  # right x forward
        depth = np.empty((self.height, self.width), np.float32)
        mask = np.zeros((self.height, self.width), np.int32)
        _cast(eye, forward, right, up, self.u, self.v, self.wall, self.wall_special, self.world.spec.cell_m,
              self.world.spec.wall_height_m, _obstacle_table(self.world), cfg.far_clip_m, depth, mask, self.cull)
        return depth, (mask if self.special.size else None)


@numba.njit(cache=True, fastmath=False)
def _cast(eye, forward, right, up, us, vs, wall, wall_special, cell, wall_h, obstacles, far, depth, mask, cull):
    h_img, w_img = depth.shape
    candidates = np.empty(obstacles.shape[0], np.int64)
    for j in range(w_img):
        n = _column_candidates(eye, forward, right, up, us[j], vs[0], vs[h_img - 1], obstacles, candidates, cull)
        for i in range(h_img):
            dx, dy, dz = _ray(forward, right, up, us[j], vs[i])
            best, special = far, 0
            if dz < 0.0:
                t = (FLOOR_TOP_M - eye[2]) / dz
                if 0.0 < t < best:
                    best = t
            t, sp = _walk_walls(eye[0], eye[1], eye[2], dx, dy, dz, wall, wall_special, cell, wall_h, best)
            if t < best:
                best, special = t, sp
            l2 = dx * dx + dy * dy
            length = math.sqrt(l2)
            for m in range(n):
                k = candidates[m]
                # quick reject: the footprint's circle misses the ray's ground track, or lies beyond the best hit
                ox, oy, radius = obstacles[k, 1] - eye[0], obstacles[k, 2] - eye[1], obstacles[k, 10]
                along = ox * dx + oy * dy
                across = ox * dy - oy * dx
                if across * across > radius * radius * l2 or along - radius * length > best * l2:
                    continue
                t = _hit_obstacle(eye[0], eye[1], eye[2], dx, dy, dz, obstacles[k])
                if t < best:
                    best, special = t, int(obstacles[k, 7])
            depth[i, j] = best
            mask[i, j] = special


@numba.njit(cache=True, inline="always")
def _ray(forward, right, up, u, v):
    """The direction of the ray through image coordinates (u, v): unit forward component, so its parameter t is
    the planar depth itself."""
    return (forward[0] + u * right[0] + v * up[0], forward[1] + u * right[1] + v * up[1],
            forward[2] + u * right[2] + v * up[2])


@numba.njit(cache=True)
def _column_candidates(eye, forward, right, up, u, v_top, v_bottom, obstacles, out, cull):
    """The obstacles (indices, in order, into out[:n]; returns n) that a ray of one image column can hit.

    The column's rays' ground tracks are convex combinations of those of its top and bottom rows, so they lie in
    the fan between the two: an obstacle whose footprint circle (grown by a rounding margin) lies outside that fan,
    or behind both edges, is missed by every ray of the column. Why: testing every obstacle for every ray was half
    of a generated world's render (9 obstacles, profiled); dropping only obstacles no ray hits keeps every pixel."""
    n = 0
    ax, ay, _ = _ray(forward, right, up, u, v_top)
    bx, by, _ = _ray(forward, right, up, u, v_bottom)
    la, lb = math.hypot(ax, ay), math.hypot(bx, by)
    for k in range(obstacles.shape[0]):
        ox, oy = obstacles[k, 1] - eye[0], obstacles[k, 2] - eye[1]
        reach = obstacles[k, 10] * (1 + 1e-6) + 1e-6
        if cull and la > 0 and lb > 0:
            if ox * ax + oy * ay < -reach * la and ox * bx + oy * by < -reach * lb:
                continue  # behind both edges of the fan
            cross_a, cross_b = ox * ay - oy * ax, ox * by - oy * bx
            if cross_a * cross_b > 0 and min(abs(cross_a) / la, abs(cross_b) / lb) > reach:
                continue  # beside the fan: its nearest ray is an edge's, and that one misses
        out[n] = k
        n += 1
    return n


@numba.njit(cache=True)
def _walk_walls(ox, oy, oz, dx, dy, dz, wall, wall_special, cell, wall_h, t_max):
    """Nearest t at which the ray enters a wall cell below the wall's top (inf if none before t_max)."""
    rows, cols = wall.shape
    c, r = int(math.floor(ox / cell)), int(math.floor(oy / cell))
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    inf = math.inf
    t_dc = abs(cell / dx) if dx != 0.0 else inf
    t_dr = abs(cell / dy) if dy != 0.0 else inf
    t_c = ((c + (step_c > 0)) * cell - ox) / dx if dx != 0.0 else inf
    t_r = ((r + (step_r > 0)) * cell - oy) / dy if dy != 0.0 else inf
    t = 0.0
    while t < t_max:
        if not (0 <= r < rows and 0 <= c < cols):
            return inf, 0  # outside the grid: nothing more to hit (the far clip)
        if wall[r, c]:
            z = oz + t * dz
            if 0.0 <= z <= wall_h:
                return t, int(wall_special[r, c])
            if z > wall_h and dz > 0:
                return inf, 0  # above every wall and climbing
        if t_c < t_r:
            t, c, t_c = t_c, c + step_c, t_c + t_dc
        else:
            t, r, t_r = t_r, r + step_r, t_r + t_dr
    return inf, 0


@numba.njit(cache=True)
def _hit_obstacle(ox, oy, oz, dx, dy, dz, ob):
    """Entry t of the ray into one obstacle (a yawed box or an upright cylinder from z = 0), inf on a miss."""
    kind, cx, cy, hx, hy, height = ob[0], ob[1], ob[2], ob[4], ob[5], ob[6]
    px, py = ox - cx, oy - cy
    inf = math.inf
    if kind == 1:  # cylinder of radius hx, drawn as PyBullet draws it
        r = hx * CYLINDER_VISUAL_SCALE
        a = dx * dx + dy * dy
        b = 2 * (px * dx + py * dy)
        cc = px * px + py * py - r * r
        t_side = inf
        if a > 0:
            disc = b * b - 4 * a * cc
            if disc >= 0:
                t0 = (-b - math.sqrt(disc)) / (2 * a)
                if t0 > 0 and 0 <= oz + t0 * dz <= height:
                    t_side = t0
        t_top = inf
        if dz < 0 and oz > height:
            t1 = (height - oz) / dz
            qx, qy = px + t1 * dx, py + t1 * dy
            if qx * qx + qy * qy <= r * r:
                t_top = t1
        return min(t_side, t_top)
    c, s = ob[8], ob[9]
    lx, ly = c * px + s * py, -s * px + c * py  # into the box's frame
    ldx, ldy = c * dx + s * dy, -s * dx + c * dy
    t_near, t_far = -inf, inf
    t_near, t_far = _slab(lx, ldx, -hx, hx, t_near, t_far)
    t_near, t_far = _slab(ly, ldy, -hy, hy, t_near, t_far)
    t_near, t_far = _slab(oz, dz, 0.0, height, t_near, t_far)
    return t_near if 0 < t_near <= t_far else inf


@numba.njit(cache=True, inline="always")
def _slab(o, d, lo, hi, t_near, t_far):
    """Clip the ray's [t_near, t_far] to one slab lo <= o + t d <= hi (an empty interval when it misses)."""
    if d == 0.0:
        if o < lo or o > hi:
            return math.inf, -math.inf
        return t_near, t_far
    t1, t2 = (lo - o) / d, (hi - o) / d
    if t1 > t2:
        t1, t2 = t2, t1
    return max(t_near, t1), min(t_far, t2)


class FastRobot:
    """The robot's rectangle moved along the unicycle arc; contact by 2-D separating axes. Same API as robot.Robot."""

    def __init__(self, world: World):
        self.world = world
        self.wall, _ = _wall_grids(world)
        self.wall_body = next((b for b, cls in world.body_class.items() if cls == WALL), -1)
        self.pose = Pose(0.0, 0.0, 0.0)

    def set_pose(self, pose: Pose) -> None:
        self.pose = pose

    def contacts(self) -> list[int]:
        """What the robot's footprint overlaps now: obstacle bodies, or the world's first wall body for a wall."""
        hits = _touching(self.pose.x, self.pose.y, self.pose.yaw, self.wall, self.world.spec.cell_m,
                         _obstacle_table(self.world))
        bodies = [self.world.obstacle_bodies[k] for k in range(len(hits) - 1) if hits[k]]
        if hits[-1]:
            bodies.append(self.wall_body)
        return sorted(bodies)  # as PyBullet reports them (walls were built first)

    def drive(self, v: float, w: float, dt: float) -> list[int]:
        """Move by one command; on contact stay where we were and return what was hit."""
        before = self.pose
        self.pose = integrate(before, v, w, dt)
        hit = self.contacts()
        if hit:
            self.pose = before
        return hit


@numba.njit(cache=True)
def _touching(x, y, yaw, wall, cell, obstacles):
    """Per obstacle whether the robot's rectangle overlaps its footprint; the last slot is 'any wall cell'."""
    n = obstacles.shape[0]
    out = np.zeros(n + 1, np.bool_)
    hl, hw = LENGTH_M / 2, WIDTH_M / 2
    c, s = math.cos(yaw), math.sin(yaw)
    for k in range(n):
        kind, cx, cy, oyaw, hx, hy = obstacles[k, 0], obstacles[k, 1], obstacles[k, 2], obstacles[k, 3], obstacles[k, 4], obstacles[k, 5]
        if kind == 1:  # circle: nearest point of the rectangle to the centre
            px, py = cx - x, cy - y
            lx, ly = c * px + s * py, -s * px + c * py
            qx, qy = min(max(lx, -hl), hl), min(max(ly, -hw), hw)
            out[k] = (lx - qx) ** 2 + (ly - qy) ** 2 < hx * hx
        else:
            out[k] = _rects_overlap(x, y, yaw, hl, hw, cx, cy, oyaw, hx, hy)
    r = math.hypot(hl, hw)
    rows, cols = wall.shape
    for row in range(int(math.floor((y - r) / cell)), int(math.floor((y + r) / cell)) + 1):
        for col in range(int(math.floor((x - r) / cell)), int(math.floor((x + r) / cell)) + 1):
            inside = 0 <= row < rows and 0 <= col < cols
            if (not inside or wall[row, col]) and _rects_overlap(x, y, yaw, hl, hw, (col + 0.5) * cell,
                                                                 (row + 0.5) * cell, 0.0, cell / 2, cell / 2):
                out[n] = True
                return out
    return out


@numba.njit(cache=True)
def _rects_overlap(ax, ay, ayaw, ahx, ahy, bx, by, byaw, bhx, bhy):
    """Separating-axis test of two rectangles (centre, yaw, half extents); touching edges do not overlap."""
    axes = ((math.cos(ayaw), math.sin(ayaw)), (-math.sin(ayaw), math.cos(ayaw)),
            (math.cos(byaw), math.sin(byaw)), (-math.sin(byaw), math.cos(byaw)))
    dx, dy = bx - ax, by - ay
    for ux, uy in axes:
        ra = ahx * abs(math.cos(ayaw) * ux + math.sin(ayaw) * uy) + ahy * abs(-math.sin(ayaw) * ux + math.cos(ayaw) * uy)
        rb = bhx * abs(math.cos(byaw) * ux + math.sin(byaw) * uy) + bhy * abs(-math.sin(byaw) * ux + math.cos(byaw) * uy)
        if abs(dx * ux + dy * uy) >= ra + rb:
            return False
    return True


def nearest_hit(world: World, pose: Pose, within_m: float = 0.5) -> tuple[str, str]:
    """The class and surface of the wall or obstacle nearest to the robot's centre (what a collision report names)."""
    best, nearest = within_m, (WALL, "normal")
    for ob, (x, y, yaw) in zip(world.spec.obstacles, world.poses):
        w, d, _ = ob.size
        px, py = pose.x - x, pose.y - y
        if ob.kind == "person":
            dist = math.hypot(px, py) - w / 2
        else:  # distance to a rectangle, in its frame
            c, s = math.cos(yaw), math.sin(yaw)
            lx, ly = abs(c * px + s * py) - w / 2, abs(-s * px + c * py) - d / 2
            dist = math.hypot(max(lx, 0.0), max(ly, 0.0)) + min(max(lx, ly), 0.0)
        if dist < best:
            best, nearest = dist, (ob.kind, ob.surface)
    r = int(math.ceil(best / MAP_RES_M)) + 1  # wall cells of the 5 cm map nearer than the best obstacle
    ri, ci = int(pose.y / MAP_RES_M), int(pose.x / MAP_RES_M)
    r0, c0 = max(ri - r, 0), max(ci - r, 0)
    ys, xs = np.nonzero(world.static_map[r0 : ri + r + 1, c0 : ci + r + 1])
    if ys.size:
        wx, wy = (xs + c0 + 0.5) * MAP_RES_M, (ys + r0 + 0.5) * MAP_RES_M
        d = np.hypot(wx - pose.x, wy - pose.y) - MAP_RES_M / 2
        k = int(np.argmin(d))
        if d[k] < best:  # the wall cell's surface: its grid character
            r, c = world.spec.cell_at(wx[k], wy[k])
            nearest = (WALL, GRID_CHARS.get(world.rows[r][c], "normal"))
    return nearest
