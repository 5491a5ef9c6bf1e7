# The pointgoal teacher with memory (issue 36): teacher-pointgoal.yaml's ranges teacher, and after the goal the
# trail of its own odometry path, 8 bearing sectors of breadcrumbs within 3 m (runtime/trail.py), so that a
# teacher trapped in a pocket or round an island sees that it has been there. The student of it gets the same
# 8 values as constant planes after the goal's; the Navigator computes them from the robot's odometry.
extends: ../teacher-pointgoal.yaml
observation:
  trail_sectors: 8
