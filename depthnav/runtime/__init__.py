"""What runs on the robot: preprocessing, temporal context and the ONNX Navigator. Imports neither torch nor
pybullet (tests/test_export.py proves it in a clean interpreter)."""
