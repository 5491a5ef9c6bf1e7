# fast.yaml's corridor stage continued (`--init <fast run>/checkpoints/latest.pt`): the second half of
# checkpoints/paper.pt.
extends: fast.yaml
stages:
- name: corridor
  world: corridor
  max_steps: 1000000
  target: {metric: collision_free_rate, threshold: 0.95, window: 50}
seed: 1
