"""depthnav: low-compute depth-only robot navigation learned by PPO in PyBullet.

Importing the package registers its Gymnasium ids (by entry-point string: nothing heavy is imported
until gym.make). The deploy runtime imports this file too, on a robot without gymnasium: then there
is nothing to register.
"""

__version__ = "0.1.0"

try:
    from gymnasium import registry as _registry, register as _register
except ImportError:  # the torch-free, gymnasium-free deploy runtime
    pass
else:
    for _world, _id in (("maze", "depthnav/Maze-v0"), ("corridor", "depthnav/Corridor-v0"),
                        ("unseen", "depthnav/Unseen-v0"), ("procedural:train", "depthnav/Procedural-v0")):
        if _id not in _registry:
            # registered ids act in [-1, 1]^2 (mapped to (v, w) inside; the command is in info["command"])
            _register(_id, entry_point="depthnav.envs.env:DepthNavEnv", kwargs={"world": _world, "normalized_actions": True})
