# teacher-pointgoal.yaml with a reverse gear (issue 36): on the goal-test split 33 of the pointgoal student's 41
# collisions and 8 of its teacher's 200 episodes were turns in place into a wall or obstacle beside the robot, which
# the camera sees only inside the depth rule's 0.2 m; backing off first frees the turn. `task.v_min: -0.1` lets the
# policy reverse at up to 0.1 m/s (docs/model.md, "Reverse gear"). One change against teacher-pointgoal.yaml; judged
# against the shipped teacher (seed 0) at the same steps and on goal-validation 200 (seed 60, fast).
# Result: 67.0% against 83.5% (collisions 12.0%, 13 of them reversing; timeouts 21.0%): dropped (docs/history.md).
extends: ../teacher-pointgoal.yaml
task:
  v_min: -0.1
