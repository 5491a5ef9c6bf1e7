teacher: /work/main/runs/seed1/teacher-pointgoal.pt
co_teachers: []
expert_behind_m: 0.0
worlds:
- procedural:goal-train
- procedural:goal-train
- maze
rounds: 3
frames_per_round: 40000
beta:
- 1.0
- 0.5
- 0.25
epochs: 3
lr: 0.001
batch_size: 256
student_std: 0.3
episode_steps: 1000
turn_noise: 0.0
turn_noise_hold: 5
action_planes: true
action_dropout: 0.0
keyframe_weight: 0.0
keyframe_on: command
validation_world: procedural:goal-validation
validation_episodes: 30
validation_time_s: 180.0
workers: 2
threads: 2
sim: fast
seed: 1
network:
  conv1_channels: 8
  conv1_kernel: 5
  conv1_stride: 2
  conv2_channels: 16
  conv2_kernel: 3
  fc1: 512
  fc2: 256
  init_std: 0.6
camera:
  hfov_deg: 87.0
  width: 640
  height: 360
  render: direct
  mount_height_m: 0.2
  mount_forward_m: 0.06
  tilt_deg: 10.0
  min_range_m: 0.2
  max_range_m: 6.0
  gray_max_m: 7.3
  near_clip_m: 0.02
  far_clip_m: 12.0
  artefacts:
    range_holes: true
    edge_dropout: true
    edge_jump_m: 0.25
    edge_band_px: 3
    surface_holes: true
    surface_hole_prob: 0.85
    noise: true
    noise_coeff: 0.004
  randomize:
    tilt_deg: 0.0
    mount_height_m: 0.0
    hfov_deg: 0.0
    surface_hole_prob: 0.0
    noise_scale: 0.0
preprocess:
  encoding: log
  resize: true
  scale: 0.1
  crop: true
  keep_rows: 27
  inpaint: true
  inpaint_radius: 3.0
  noise: true
  noise_std: 15.0
  normalize: true
  mean: 0.5
  std: 0.5
task:
  kind: pointgoal
  goal_radius_m: 0.3
  goal: null
  goal_geodesic_m:
  - 3.0
  - 15.0
  odometry:
    scale_std: 0.01
    turn_scale_std: 0.01
    heading_walk_deg: 0.5
  collision_penalty: -100.0
  motion_reward: 1.0
  max_episode_steps: 1000
  control_hz: 10.0
  v_max: 0.22
  w_max: 0.5
  v_min: 0.0
  depth_rule: true
  depth_rule_value: 7
  depth_rule_fraction: 0.05
  action_latency_steps: 0
  progress_reward: 0.0
  goal_reward: 0.0
  clearance_penalty: 0.0
  clearance_m: 0.25
  wall_follow_reward: 0.0
  wall_follow_m: 0.4
  wall_follow_towards_goal: false
  step_penalty: 0.0
generator: null
safety:
  stop_m: 0.4
  pixels: 3
  horizon_s: 2.0
  near_m: 0.0
collect_behind_stop: true
