"""A TurtleBot3 Burger-like differential-drive robot in PyBullet.

The body is kinematic at the control rate: each 10 Hz command (v, w) moves it along the exact
unicycle arc, then PyBullet's collision detection reports contacts. A step that ends in contact is
undone, so the robot never passes through anything; the contact ends the episode. Simulating wheel
dynamics would cost far more than the 1,000 steps/s target allows and adds nothing the policy sees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .quiet_pybullet import p

LENGTH_M = 0.138  # Burger footprint: 138 mm long (x), 178 mm wide (y), 192 mm tall
WIDTH_M = 0.178
HEIGHT_M = 0.192
WHEEL_SEPARATION_M = 0.160
MASS_KG = 1.0
GROUND_CLEARANCE_M = 0.005  # the collision box floats just above the floor so the floor never "touches"
RADIUS_M = math.hypot(LENGTH_M, WIDTH_M) / 2  # circumscribed radius, for map clearance


@dataclass
class Pose:
    x: float
    y: float
    yaw: float


def integrate(pose: Pose, v: float, w: float, dt: float) -> Pose:
    """Exact unicycle motion for constant (v, w) over dt."""
    if abs(w) < 1e-9:
        return Pose(pose.x + v * dt * math.cos(pose.yaw), pose.y + v * dt * math.sin(pose.yaw), pose.yaw)
    yaw = pose.yaw + w * dt
    r = v / w
    x = pose.x + r * (math.sin(yaw) - math.sin(pose.yaw))
    y = pose.y - r * (math.cos(yaw) - math.cos(pose.yaw))
    return Pose(x, y, math.atan2(math.sin(yaw), math.cos(yaw)))


def wheel_speeds(v: float, w: float) -> tuple[float, float]:
    """Left and right wheel rim speeds (m/s) for a command: what the Burger's motors would run."""
    return v - w * WHEEL_SEPARATION_M / 2, v + w * WHEEL_SEPARATION_M / 2


class Robot:
    """The robot body in one PyBullet client."""

    def __init__(self, client: int, ignore_bodies: tuple[int, ...] = ()):
        self.client = client
        self.ignore = set(ignore_bodies)
        half = [LENGTH_M / 2, WIDTH_M / 2, (HEIGHT_M - GROUND_CLEARANCE_M) / 2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.1, 0.1, 0.1, 1], physicsClientId=client)
        self.body = p.createMultiBody(MASS_KG, col, vis, basePosition=[0, 0, -5], physicsClientId=client)
        self.pose = Pose(0.0, 0.0, 0.0)

    def set_pose(self, pose: Pose) -> None:
        self.pose = pose
        z = GROUND_CLEARANCE_M + (HEIGHT_M - GROUND_CLEARANCE_M) / 2
        p.resetBasePositionAndOrientation(self.body, [pose.x, pose.y, z], p.getQuaternionFromEuler([0, 0, pose.yaw]),
                                          physicsClientId=self.client)

    def contacts(self) -> list[int]:
        """Bodies the robot touches now (floor excluded)."""
        p.performCollisionDetection(physicsClientId=self.client)
        points = p.getContactPoints(bodyA=self.body, physicsClientId=self.client)
        return sorted({pt[2] for pt in points if pt[2] not in self.ignore and pt[8] <= 0.0})

    def drive(self, v: float, w: float, dt: float) -> list[int]:
        """Move by one command; on contact stay where we were and return what was hit."""
        before = self.pose
        self.set_pose(integrate(before, v, w, dt))
        hit = self.contacts()
        if hit:
            self.set_pose(before)
        return hit
