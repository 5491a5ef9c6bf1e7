"""Two honest baselines that drive the same env through the same episodes as the learned policy.

- ReactiveController: hand-written, no learning, steers from the same preprocessed depth image.
  Each pixel is an obstacle when it reads nearer than the flat floor would at that row (so low
  bricks count, the floor does not); the nearest obstacle per column sector decides: drive toward
  the most open sector, or turn in place (keeping the turn's direction) when the way ahead is shut.
- MapPlanner: knows the world's ground-truth map and the robot's pose (the paper's map-based ROS
  navigation stand-in): A* on the 5 cm occupancy grid grown by the robot's radius, with a cost for
  passing near walls, then pure pursuit along the path.
- GoalFieldExpert: the same map and cost as a cost-to-go field, so it answers from any pose (DAgger's
  expert, `teacher: expert`); not a baseline for the table.
- Bug2 (pointgoal): the classic mapless goal-reacher on the depth frame and the drifting odometry.
- DepthMapPursuit (pointgoal): no learning; the map the depth frames build (runtime/goalmap.py) and pure pursuit of
  its subgoal: what the map alone does, the learned policy's part left out.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from ..config.schema import CameraConfig, PreprocessConfig, TaskConfig
from .env import frame_floor_depth, pipeline_params
from ..runtime.safety import FLOOR_FRACTION, frame_depth
from ..sim.robot import RADIUS_M
from ..sim.worlds import MAP_RES_M, World, clearance_map


class ReactiveController:
    """Depth-image reactive steering (no learning)."""

    name = "reactive"

    def __init__(self, camera: CameraConfig, preprocess: PreprocessConfig, task: TaskConfig, sectors: int = 7):
        self.task, self.sectors = task, sectors
        self.params = pipeline_params(camera, preprocess)
        self.floor_depth = frame_floor_depth(camera, preprocess)
        self.turn = 0.0

    def reset(self, env) -> None:
        self.turn = 0.0

    def clearance(self, obs: np.ndarray) -> np.ndarray:
        """Metres to the nearest obstacle pixel in each column sector of the newest frame (left to right, 4 m cap)."""
        depth = frame_depth(obs[0], self.params)
        obstacle = (depth < FLOOR_FRACTION * self.floor_depth) & (depth > 0)
        near = np.where(obstacle, depth, np.inf)
        return np.minimum([np.min(s) for s in np.array_split(near, self.sectors, axis=1)], 4.0)

    def act(self, obs: np.ndarray, env=None) -> np.ndarray:
        clearance = self.clearance(obs)
        mid = self.sectors // 2
        ahead = clearance[mid - 1 : mid + 2].min()
        v_max, w_max = self.task.v_max, self.task.w_max
        # shut ahead, or something at the edge of view about to come within the 0.2 m rule:
        # turn in place toward the open side, and keep turning that way until clear
        if ahead < 0.5 or clearance.min() < 0.3:
            if self.turn == 0.0:
                self.turn = 1.0 if clearance[:mid].sum() > clearance[mid + 1 :].sum() else -1.0
            return np.array([0.0, self.turn * w_max], np.float32)
        self.turn = 0.0
        # columns run left to right in the image and positive w turns left: steer toward room,
        # and away from whichever side is nearest
        left, right = clearance[:mid].mean(), clearance[mid + 1 :].mean()
        steer = 1.2 * (left - right) / max(left + right, 1e-6)
        steer += 0.5 * (max(0.0, 0.8 - clearance[mid + 1 :].min()) - max(0.0, 0.8 - clearance[:mid].min()))
        v = v_max * float(np.clip((ahead - 0.4) / 1.0, 0.2, 1.0))
        return np.array([v, float(np.clip(steer, -1, 1)) * w_max], np.float32)


class MapPlanner:
    """Ground-truth map + pose: A* path, then pure pursuit."""

    name = "map"

    def __init__(self, task: TaskConfig, lookahead_m: float = 0.35, margin_m: float = 0.1):
        self.task, self.lookahead, self.margin = task, lookahead_m, margin_m
        self.path: np.ndarray | None = None

    def reset(self, env) -> None:
        world: World = env.world
        pose = env.robot.pose
        self.path = plan(world, (pose.x, pose.y), RADIUS_M + self.margin)
        self.index = 0

    def act(self, obs: np.ndarray, env) -> np.ndarray:
        pose = env.robot.pose
        if self.path is None or len(self.path) == 0:
            return np.array([0.0, 0.0], np.float32)
        d = np.hypot(self.path[:, 0] - pose.x, self.path[:, 1] - pose.y)
        self.index = max(self.index, int(np.argmin(d[self.index : self.index + 40])) + self.index)
        ahead = np.nonzero(d[self.index :] > self.lookahead)[0]
        target = self.path[self.index + ahead[0]] if len(ahead) else self.path[-1]
        return pursue(pose, target, self.task)


def pursue(pose, target, task: TaskConfig, smooth: bool = False) -> np.ndarray:
    """Pure pursuit toward a target point: turn in place when it is more than 0.5 rad off, else drive and steer.
    `smooth`: no switch; the speed falls with the cube of the cosine of the error (0.67 at 0.5 rad, 0 at 90 deg),
    a label a regression can follow (the switch made the speed label jump between 0 and full at sharp corners).
    """
    err = math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.yaw
    err = math.atan2(math.sin(err), math.cos(err))
    w = float(np.clip(2.0 * err, -task.w_max, task.w_max))
    if smooth:
        return np.array([task.v_max * max(0.0, math.cos(err)) ** 3, w], np.float32)
    if abs(err) > 0.5:
        return np.array([0.0, w], np.float32)
    return np.array([task.v_max * math.cos(err), w], np.float32)


class GoalFieldExpert:
    """The map planner as a DAgger expert: correct from any pose, not only along one planned path.

    A cost-to-go field (Dijkstra from the goal cells, with the map planner's cost for passing near walls);
    each step descends it `lookahead_m` from the robot and pursues that point. A student driving off the
    planner's path (which DAgger is for) still gets the planner's answer there.

    The student sees no goal, so where both ways lead there (a loop) the expert should not choose by the goal:
    with `behind_m` > 0 the floor behind the robot (a half disc of that radius) costs as much as the band along
    the walls, replanned every `replan_steps` steps, so the expert goes on the way the robot faces and turns
    back only where that way is shut (a dead end), a rule a policy that sees only ahead can follow.
    """

    name = "expert"

    def __init__(self, task: TaskConfig, lookahead_m: float = 0.35, margin_m: float = 0.1, behind_m: float = 0.0,
                 replan_steps: int = 5):
        self.task, self.lookahead, self.margin, self.behind = task, lookahead_m, margin_m, behind_m
        self.replan_steps = replan_steps
        self.base: np.ndarray | None = None
        self.goal: list | None = None
        self.field: np.ndarray | None = None
        self.layout: tuple | None = None
        self.steps = 0

    def reset(self, env) -> None:
        world: World = env.world
        layout = (world.spec.name, tuple(map(tuple, np.round(world.poses, 4))) if len(world.poses) else ())
        if layout != self.layout:
            self.base, self.goal = cost_map(world, RADIUS_M + self.margin)
            self.field, self.layout = None, layout
        if self.field is None or self.behind > 0:
            self.field = self._plan(env.robot.pose)
        self.steps = 0

    def _plan(self, pose) -> np.ndarray:
        from skimage.graph import MCP_Geometric

        cost = self.base
        if self.behind > 0:
            y, x = (np.indices(cost.shape) + 0.5) * MAP_RES_M
            dx, dy = x - pose.x, y - pose.y
            back = (dx * math.cos(pose.yaw) + dy * math.sin(pose.yaw) < -0.05) & (np.hypot(dx, dy) < self.behind)
            cost = cost.copy()
            cost[back] = np.maximum(cost[back], BAND_COST)
        field, _ = MCP_Geometric(cost).find_costs(self.goal)
        return field

    def act(self, obs: np.ndarray, env) -> np.ndarray:
        pose = env.robot.pose
        self.steps += 1
        if self.behind > 0 and self.steps % self.replan_steps == 0:
            self.field = self._plan(pose)
        rows, cols = self.field.shape
        r, c = min(rows - 1, max(0, int(pose.y / MAP_RES_M))), min(cols - 1, max(0, int(pose.x / MAP_RES_M)))
        for _ in range(int(round(self.lookahead / MAP_RES_M))):
            window = self.field[max(0, r - 1) : r + 2, max(0, c - 1) : c + 2]
            dr, dc = np.unravel_index(int(np.argmin(window)), window.shape)
            if window[dr, dc] >= self.field[r, c]:  # in the goal region (all 0 there): nothing lower nearby
                break
            r, c = max(0, r - 1) + dr, max(0, c - 1) + dc
        return pursue(pose, ((c + 0.5) * MAP_RES_M, (r + 0.5) * MAP_RES_M), self.task, smooth=True)


BAND_COST = 200.0  # per cell inside the band along walls and obstacles: passable only to get out of it


def cost_map(world: World, inflate_m: float) -> tuple[np.ndarray, list]:
    """Per-cell cost of the 5 cm map and the goal cells to plan to: the planner's near-wall cost on the grown
    map; inside the grown band a high but finite cost (a robot that is there is led out); walls impassable."""
    grown, walls = world.occupancy_map(inflate_m), world.occupancy_map(0.0)
    cost = np.where(grown > 0, BAND_COST, near_wall_cost(grown))
    cost[walls > 0] = np.inf
    goal = goal_cells(world) & (grown == 0)
    if not goal.any():
        raise ValueError(f"world {world.spec.name}: no reachable goal cell")
    return cost, list(zip(*np.nonzero(goal)))


def near_wall_cost(occ: np.ndarray) -> np.ndarray:
    """The planner's per-cell cost on a grown map: 1 in the open, up to 3 next to the grown band."""
    return 1.0 + 2.0 / (1.0 + 10.0 * clearance_map(occ))


def goal_cells(world: World) -> np.ndarray:
    """The goal region (the G cells, or a pointgoal episode's disk) on the 5 cm maps."""
    return world.goal_mask(MAP_RES_M, world.static_map.shape)


def plan(world: World, start: tuple[float, float], inflate_m: float) -> np.ndarray | None:
    """A* from start to the nearest goal cell on the grown map; a cost keeps the path off the walls."""
    occ = world.occupancy_map(inflate_m)
    cost = near_wall_cost(occ)
    rows, cols = occ.shape
    goal = goal_cells(world) & (occ == 0)
    if not goal.any():
        return None
    gy, gx = np.nonzero(goal)
    gy, gx = gy[:: max(1, len(gy) // 50)], gx[:: max(1, len(gx) // 50)]  # a thinned goal set keeps h() cheap
    s = (min(rows - 1, int(start[1] / MAP_RES_M)), min(cols - 1, int(start[0] / MAP_RES_M)))
    if occ[s]:  # starting inside the grown map (close to a wall): step to the nearest free cell
        fy, fx = np.nonzero(occ == 0)
        i = int(np.argmin((fy - s[0]) ** 2 + (fx - s[1]) ** 2))
        s = (int(fy[i]), int(fx[i]))

    def h(cell: tuple[int, int]) -> float:
        return float(np.min(np.hypot(gy - cell[0], gx - cell[1])))

    steps = [(-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0), (-1, -1, 1.414), (-1, 1, 1.414), (1, -1, 1.414), (1, 1, 1.414)]
    best = {s: 0.0}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(h(s), 0.0, s)]
    end = None
    while heap:
        _, g, cell = heapq.heappop(heap)
        if g > best.get(cell, math.inf):
            continue
        if goal[cell]:
            end = cell
            break
        for dr, dc, length in steps:
            nxt = (cell[0] + dr, cell[1] + dc)
            if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols) or occ[nxt]:
                continue
            ng = g + length * cost[nxt]
            if ng < best.get(nxt, math.inf):
                best[nxt] = ng
                parent[nxt] = cell
                heapq.heappush(heap, (ng + h(nxt), ng, nxt))
    if end is None:
        return None
    cells = [end]
    while cells[-1] in parent:
        cells.append(parent[cells[-1]])
    cells.reverse()
    return (np.array(cells, np.float64)[:, ::-1] + 0.5) * MAP_RES_M  # (x, y) in metres


class Bug2:
    """The classic mapless goal-reacher (Lumelsky & Stepanov 1987) on what a depth student has: the preprocessed
    frame and the odometry estimate (never the map or the true pose). Head for the goal; when the way ahead is shut,
    follow the obstacle's boundary keeping it on the right (from the frame's column sectors, as the reactive
    controller reads them) until the start-goal line is met again nearer the goal with the way to it open."""

    name = "bug2"

    def __init__(self, camera: CameraConfig, preprocess: PreprocessConfig, task: TaskConfig, sectors: int = 7,
                 hit_m: float = 0.7, keep_m: float = 0.6):  # chosen on goal-validation episodes 0-19 (60%)
        self.reactive = ReactiveController(camera, preprocess, task, sectors)
        self.task, self.hit_m, self.keep_m = task, hit_m, keep_m

    def reset(self, env) -> None:
        self.start, self.goal_of_line = (env.odometry.pose.x, env.odometry.pose.y), env.goal
        self.following, self.hit_distance = False, math.inf

    def act(self, obs: np.ndarray, env) -> np.ndarray:
        pose, goal, task = env.odometry.pose, env.goal, self.task
        clearance = self.reactive.clearance(obs)
        mid = len(clearance) // 2
        ahead, right = clearance[mid - 1 : mid + 2].min(), clearance[mid + 1 :].min()
        to_goal = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        bearing = math.remainder(math.atan2(goal[1] - pose.y, goal[0] - pose.x) - pose.yaw, math.tau)
        if self.following and self._on_m_line(pose) and to_goal < self.hit_distance - 0.3 and (
                abs(bearing) > 0.8 or ahead > self.hit_m + 0.3):
            self.following = False
        if not self.following and ahead < min(self.hit_m, to_goal) and abs(bearing) < 0.8:  # an obstacle before the goal
            self.following, self.hit_distance = True, to_goal
        if not self.following:
            return pursue(pose, goal, task)
        if ahead < self.hit_m or clearance.min() < 0.3:  # shut ahead: turn left, away from the boundary
            return np.array([0.0, task.w_max], np.float32)
        # keep the boundary keep_m off on the right; where it falls away, bend right to wrap round it
        w = float(np.clip(1.5 * (self.keep_m - min(right, 1.5)), -1.0, 1.0)) * task.w_max
        return np.array([task.v_max * float(np.clip((ahead - 0.4) / 1.0, 0.3, 1.0)), w], np.float32)

    def _on_m_line(self, pose, tolerance_m: float = 0.2) -> bool:
        (sx, sy), (gx, gy) = self.start, self.goal_of_line
        length = math.hypot(gx - sx, gy - sy)
        if length < 1e-6:
            return True
        return abs((gx - sx) * (sy - pose.y) - (sx - pose.x) * (gy - sy)) / length < tolerance_m


class DepthMapPursuit:
    """Pointgoal without learning on what a depth student has (the frame, the drifting odometry): the map of the
    frames seen (runtime/goalmap.py) and pure pursuit of the point lookahead_m down its way to the goal."""

    name = "depthmap"

    def __init__(self, camera: CameraConfig, preprocess: PreprocessConfig, task: TaskConfig,
                 lookahead_m: float = 1.0, safety=None, mixed_step: float = 0.0):
        from ..runtime.goalmap import FrameMapper, GoalMap
        from ..sim.camera import contract_camera

        self.task, self.safety = task, safety  # safety: the learned policy's stop (runtime/safety.py), if asked
        self.mapper = FrameMapper(GoalMap(lookahead_m), pipeline_params(camera, preprocess), contract_camera(camera),
                                  mixed_step)  # observation.goal_map_mixed_step: the student's map rule

    def reset(self, env) -> None:
        pose = env.odometry.pose
        self.mapper.map.reset(pose.x, pose.y)
        if self.safety:
            self.safety.reset()

    def act(self, obs: np.ndarray, env) -> np.ndarray:
        pose = env.odometry.pose
        self.mapper.update(obs[0], pose.x, pose.y, pose.yaw)
        command = pursue(pose, self.mapper.map.subgoal(env.goal, pose.x, pose.y), self.task)
        return self.safety.command(obs[0], command) if self.safety else command
