# fast.yaml on the fast backend: the base of sweeps/table2.yaml (the paper's Table 2 with pure PPO).
extends: fast.yaml
stages:
- name: maze
  world: maze
  sim: fast
  max_steps: 300000
  target: {metric: collision_free_rate, threshold: 0.95, window: 50}
- name: corridor
  world: corridor
  sim: fast
  max_steps: 500000
  target: {metric: collision_free_rate, threshold: 0.95, window: 50}
