# Issue 9's curriculum: the paper's two worlds, then generated worlds of growing difficulty, each
# generated stage gated on the validation split's success rate (never on unseen or the test split),
# with per-episode sensor and mount randomization. Pure PPO from depth, so it is long on 2 cores
# (about 400 env steps/s); the navigating policy comes from teacher.yaml + student.yaml instead,
# and a distilled student can be fine-tuned here with `depthnav train curricula/generated.yaml --init`.
seed: 0
ppo: {rollout_steps: 4096, minibatch_size: 256, epochs: 10, policy_lr: 3.0e-4, value_lr: 1.0e-3}
camera:
  randomize: {tilt_deg: 2.0, mount_height_m: 0.01, hfov_deg: 2.0, surface_hole_prob: 0.1, noise_scale: 0.5}
task: {max_episode_steps: 1000}
stages:
  - name: maze
    world: maze
    max_steps: 300000
    target: {metric: collision_free_rate, threshold: 0.95, window: 50}
  - name: corridor
    world: corridor
    max_steps: 500000
    target: {metric: collision_free_rate, threshold: 0.9, window: 50}
  - name: generated-easy
    world: procedural:train
    generator: {obstacles_per_10m2: 0.5, narrow_prob: 0.0, width_m: [1.2, 2.4], every_episodes: 4}
    max_steps: 1000000
    target: {metric: validation_success, threshold: 0.7, episodes: 20, every_updates: 10}
  - name: generated
    world: procedural:train
    generator: {every_episodes: 4}
    max_steps: 2000000
    target: {metric: validation_success, threshold: 0.9, episodes: 40, every_updates: 10}
