"""ROS 2 on both ends, over real DDS: a node that drives a robot with an exported policy (drive.py), the simulator
as a node (sim.py), and rosbag2 recordings for shadow mode (bag.py). Needs rclpy and the message packages
(`pip install '.[ros2]'`); nothing else in depthnav imports this package.
"""
