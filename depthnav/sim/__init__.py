"""The simulated world: worlds (hand-written and generated), robot, D455 camera, privileged ranges, and the two
backends (PyBullet, the reference; fastsim, ray casting)."""
