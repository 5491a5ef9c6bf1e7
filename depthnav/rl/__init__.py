"""Learning: the actor-critic, PPO, the curriculum trainer, checkpoints, DAgger distillation, export."""
