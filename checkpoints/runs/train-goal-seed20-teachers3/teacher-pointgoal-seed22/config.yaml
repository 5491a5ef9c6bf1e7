stages:
- name: maze
  world: maze
  max_episodes: null
  max_steps: 300000
  target:
    metric: collision_free_rate
    threshold: 0.95
    window: 100
    world: procedural:validation
    episodes: 20
    every_updates: 10
    time_limit_s: 120.0
  max_episode_steps: null
  generator: null
  sim: fast
- name: goals
  world: procedural:goal-train
  max_episodes: null
  max_steps: 1000000
  target:
    metric: validation_success
    threshold: 0.97
    window: 100
    world: procedural:goal-validation
    episodes: 30
    every_updates: 20
    time_limit_s: 180.0
  max_episode_steps: null
  generator:
    families:
    - loop
    - route
    - rooms
    - hall
    goal_families:
    - branches
    - aisles
    - rooms
    - hall
    - loop
    width_m:
    - 0.8
    - 2.4
    narrow_prob: 0.3
    narrow_width_m:
    - 0.6
    - 0.8
    jog_prob: 0.3
    size_m:
    - 6.0
    - 13.0
    obstacles_per_10m2: 1.2
    dark_wall_rate: 0.08
    reflective_wall_rate: 0.06
    dark_obstacle_rate: 0.1
    reflective_obstacle_rate: 0.05
    every_episodes: 4
    replay_worlds: []
    replay_prob: 0.0
  sim: fast
seed: 22
ppo:
  gamma: 0.99
  gae_lambda: 0.95
  clip: 0.2
  epochs: 10
  rollout_steps: 8192
  minibatch_size: 512
  policy_lr: 0.0001
  value_lr: 0.001
  max_grad_norm: 0.4
  entropy_coef: 0.0
  adam_eps: 1.0e-05
  workers: 2
  envs_per_worker: 16
  threads: 2
  critic: same
  critic_warmup_updates: 0
network:
  conv1_channels: 8
  conv1_kernel: 5
  conv1_stride: 2
  conv2_channels: 16
  conv2_kernel: 3
  fc1: 256
  fc2: 256
  init_std: 0.6
camera:
  hfov_deg: 87.0
  width: 640
  height: 360
  render: direct
  pixel_centres: false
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
  encoding: linear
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
  stop_radius_m: null
  goal: null
  goal_geodesic_m:
  - 3.0
  - 15.0
  odometry:
    scale_std: 0.01
    turn_scale_std: 0.01
    heading_walk_deg: 0.5
  collision_penalty: -100.0
  motion_reward: 0.0
  max_episode_steps: 1000
  control_hz: 10.0
  v_max: 0.22
  w_max: 0.5
  v_min: 0.0
  depth_rule: true
  depth_rule_value: 7
  depth_rule_fraction: 0.05
  action_latency_steps: 0
  progress_reward: 50.0
  goal_reward: 100.0
  clearance_penalty: 0.0
  clearance_m: 0.25
  wall_follow_reward: 0.0
  wall_follow_m: 0.4
  wall_follow_towards_goal: false
  step_penalty: 0.0
observation:
  kind: ranges
  rays: 33
  fov_deg: 87.0
  max_range_m: 4.0
  last_action: true
  range_encoding: inverse_depth
  heading_memory_s: []
  history: 1
  history_stride: 1
  action_planes: false
  goal_range_m: 10.0
  trail_sectors: 0
  trail_radius_m: 3.0
  trail_spacing_m: 0.25
  goal_map_lookahead_m: 1.5
  goal_map_reach_m: 3.0
  goal_map_replan_steps: 10
  goal_map_sectors: 8
  goal_map_mixed_step: 0.0
safety:
  stop_m: 0.0
  pixels: 3
  horizon_s: 0.0
  near_m: 0.0
  near_creep_m_s: 0.05
