# teacher-wall-long.yaml with hard-world replay (issue 10): half of the new training worlds are the 58 training
# worlds where checkpoints/teacher-wall.pt failed, mined on the train split only (400 episodes: 85.5% success, 5.5%
# collisions, 9% timeouts; `depthnav eval --world procedural:train --checkpoint checkpoints/teacher-wall.pt
# --episodes 400 --seed 0 --workers 2 --json results/train_teacher_wall_400.json`, the failed episodes' worlds).
# Its validation failures are orbits round an obstacle and U-turns before narrow passages, which uniform worlds
# show too rarely for 2.9 M steps to fix. One change to teacher-wall-long.yaml (the control: same weights, LR,
# steps and checkpoint pick). Run: `depthnav train curricula/teacher-wall-hard.yaml --init checkpoints/teacher-wall.pt`.
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator:
    every_episodes: 4
    replay_prob: 0.5
    replay_worlds: [9693055, 114170657, 187102603, 191664964, 212976215, 219350545, 228877933, 372715572, 379917794, 508244428,
      523340924, 590765871, 597953927, 643310435, 647211724, 728059808, 819697537, 834241056, 860960954, 905266064, 951503466,
      961320357, 1029560770, 1075450274, 1082894378, 1085174817, 1090476804, 1127851849, 1157715888, 1177941531, 1279402811,
      1345565296, 1377921361, 1379135125, 1383464954, 1388694483, 1429011757, 1430922684, 1472273070, 1510822926, 1529304191,
      1587613355, 1610131762, 1622723078, 1645763816, 1646872012, 1694273976, 1776046495, 1787978066, 1798679648, 1837343324,
      1984288767, 1989617295, 1992353360, 2069326381, 2095762899, 2124588917, 2130731437]
  max_steps: 2500000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {policy_lr: 5.0e-05, threads: 1}
