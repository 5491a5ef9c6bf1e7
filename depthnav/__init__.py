"""depthnav: low-compute depth-only robot navigation learned by PPO in PyBullet."""

__version__ = "0.1.0"
