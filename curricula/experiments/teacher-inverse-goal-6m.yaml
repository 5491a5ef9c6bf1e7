# teacher-inverse-goal.yaml with the ranges out to the camera's 6 m (issue 10). With goal_reward the teacher still
# times out in 14 of 17 validation halls: read with --plot (seeds 11, 12) it heads east, meets an obstacle
# 1-2 m short of the east wall, turns to avoid it and keeps turning into a U-turn. In a hall nothing within
# 4 m gives it a heading to come back to; the simulated D455 reads depth to 6 m (camera.max_range_m), so the
# teacher may see as far as the student. One change against teacher-inverse-goal.yaml; run with `--init
# checkpoints/teacher-inverse.pt` (its input layer reads 0.2 m / 6 m = 0.033 where it read 0.05 for "nothing").
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 1200000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {threads: 1}
task: {goal_reward: 100.0, wall_follow_reward: 0.0}
observation: {max_range_m: 6.0}
