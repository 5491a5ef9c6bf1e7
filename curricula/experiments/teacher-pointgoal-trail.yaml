# The pointgoal teacher with the trail as memory (issue 36): the memoryless teacher and after the goal the trail of
# its own odometry path, 8 bearing sectors of breadcrumbs within 3 m (runtime/trail.py). Seed 0: 70.0% of 200
# goal-validation episodes (memoryless 57.5%); superseded by the goal map (docs/history.md).
extends: teacher-pointgoal-memoryless.yaml
observation:
  trail_sectors: 8
