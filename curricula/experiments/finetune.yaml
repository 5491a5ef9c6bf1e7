# PPO fine-tuning of the distilled student (issue 10, step 3): `depthnav train curricula/finetune.yaml
# --init runs/student-history/student.pt`. The student's network and input (four stacked depth frames,
# observation.history 4, stride 5) with the paper's reward plus the privileged progress term the teacher
# had (a training signal only: the policy never sees the goal), on generated training worlds, on the fast
# backend. The paper's learning rates (1e-5 actor, 3e-3 critic): the critic starts untrained while the
# actor already drives, so the actor must move slowly. 4 epochs instead of 10: the update is the cost
# here. The policy kept is best_validation.pt, chosen on the validation split every 10 updates.
extends: ../paper.yaml
stages:
- name: finetune
  world: procedural:train
  sim: fast
  generator: {every_episodes: 4}
  max_steps: 300000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 10, time_limit_s: 180}
ppo: {epochs: 4}
task: {max_episode_steps: 1000, progress_reward: 50.0}
observation: {history: 4, history_stride: 5}
