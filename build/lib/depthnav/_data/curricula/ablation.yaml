# The Table 2 ablation budget: the fast curriculum's settings with one short fixed budget for every
# row and seed (20k steps of maze, then 20k of corridor), because a full curriculum per row and seed
# does not fit a 2-core machine's session. Rows differ only by --set preprocess.* / camera.artefacts.*
seed: 0
ppo:
  rollout_steps: 4096
  minibatch_size: 256
  epochs: 10
  policy_lr: 3.0e-4
  value_lr: 1.0e-3
task:
  max_episode_steps: 1000
stages:
  - name: maze
    world: maze
    max_steps: 20480
  - name: corridor
    world: corridor
    max_steps: 20480
