"""Rollout buffer, GAE and the clipped-surrogate PPO update, each testable on its own.

Truncation (the step limit) bootstraps from the value of the episode's last observation; a
collision (termination) does not. That is the one place CleanRL's continuous PPO is wrong.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn as nn

from ..config.schema import PPOConfig
from ..errors import TrainingDiverged
from .policy import ActorCritic


def compute_gae(rewards: np.ndarray, values: np.ndarray, next_values: np.ndarray, terminated: np.ndarray,
                truncated: np.ndarray, gamma: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Advantages and returns for (T, N) arrays.

    next_values[t] is V of the observation that followed step t: the next step's observation, or
    the final observation of an episode that ended at t (before the reset).
    """
    advantages = np.zeros_like(rewards, dtype=np.float64)
    last = np.zeros(rewards.shape[1:], dtype=np.float64)
    for t in reversed(range(rewards.shape[0])):
        bootstrap = next_values[t] * (1.0 - terminated[t])
        delta = rewards[t] + gamma * bootstrap - values[t]
        carry = 1.0 - np.maximum(terminated[t], truncated[t])
        last = delta + gamma * lam * carry * last
        advantages[t] = last
    return advantages.astype(np.float32), (advantages + values).astype(np.float32)


class RolloutBuffer:
    """(T, N) storage of one rollout from N envs (with the critic's own observations for an asymmetric one)."""

    def __init__(self, steps: int, envs: int, obs_shape: tuple[int, ...], critic_shape: tuple[int, ...] | None = None):
        self.obs = np.zeros((steps, envs, *obs_shape), np.float32)
        self.critic_obs = None if critic_shape is None else np.zeros((steps, envs, *critic_shape), np.float32)
        self.u = np.zeros((steps, envs, 2), np.float32)
        self.log_prob = np.zeros((steps, envs), np.float32)
        self.values = np.zeros((steps, envs), np.float32)
        self.next_values = np.zeros((steps, envs), np.float32)
        self.rewards = np.zeros((steps, envs), np.float32)
        self.terminated = np.zeros((steps, envs), np.float32)
        self.truncated = np.zeros((steps, envs), np.float32)

    def flat(self, advantages: np.ndarray, returns: np.ndarray) -> dict[str, torch.Tensor]:
        n = self.rewards.size
        obs = torch.from_numpy(self.obs.reshape(n, *self.obs.shape[2:]))
        obs = obs.contiguous(memory_format=torch.channels_last) if obs.dim() == 4 else obs
        critic = obs if self.critic_obs is None else torch.from_numpy(self.critic_obs.reshape(n, *self.critic_obs.shape[2:]))
        return {
            "obs": obs,
            "critic_obs": critic,
            "u": torch.from_numpy(self.u.reshape(n, 2)),
            "log_prob": torch.from_numpy(self.log_prob.reshape(n)),
            "advantages": torch.from_numpy(advantages.reshape(n)),
            "returns": torch.from_numpy(returns.reshape(n)),
        }


@dataclass
class UpdateStats:
    policy_loss: float
    value_loss: float
    entropy: float
    approx_kl: float
    clip_fraction: float


def make_optimizer(policy: ActorCritic, ppo: PPOConfig) -> torch.optim.Adam:
    """One Adam, two parameter groups: the paper's policy and value learning rates."""
    return torch.optim.Adam([
        {"params": policy.actor_parameters(), "lr": ppo.policy_lr},
        {"params": policy.critic_parameters(), "lr": ppo.value_lr},
    ], eps=ppo.adam_eps, foreach=True)  # one multi-tensor step instead of a loop over parameters


def ppo_update(policy: ActorCritic, optimizer: torch.optim.Optimizer, batch: dict[str, torch.Tensor],
               ppo: PPOConfig, train_actor: bool = True) -> UpdateStats:
    """ppo.epochs passes over the batch in shuffled minibatches (torch's global RNG: part of the checkpoint).

    train_actor=False (a critic warm-up) fits the value alone: the actor's weights and Adam state stay put.
    With ppo.threads >= 2 the critic's loss and backward run on a second thread beside the actor's (the two
    networks share nothing), each op on one torch thread: the weights are those of one thread to the bit, which
    torch's own two intra-op threads do not give. The caller sets torch's thread count (1 for this).
    """
    n = batch["obs"].shape[0]
    sums = np.zeros(5)
    count = 0
    helper = ThreadPoolExecutor(1) if ppo.threads >= 2 and train_actor else None
    try:
        for _ in range(ppo.epochs):
            order = torch.randperm(n)
            for start in range(0, n - ppo.minibatch_size + 1, ppo.minibatch_size):
                idx = order[start : start + ppo.minibatch_size]
                obs = batch["obs"][idx]
                critic_obs = obs if batch["critic_obs"] is batch["obs"] else batch["critic_obs"][idx]  # gathered once
                optimizer.zero_grad(set_to_none=True)
                critic = helper.submit(_critic_step, policy, batch, idx, critic_obs, ppo) if helper else None
                policy_loss, entropy_mean, kl, clipped = _actor_step(policy, batch, idx, obs, ppo, train_actor)
                value_loss = critic.result() if critic else _critic_step(policy, batch, idx, critic_obs, ppo)
                optimizer.step()
                sums += [policy_loss.item(), value_loss.item(), entropy_mean.item(), kl, clipped]
                count += 1
    finally:
        if helper:
            helper.shutdown()
    return UpdateStats(*(sums / max(count, 1)).tolist())


def _actor_step(policy: ActorCritic, batch: dict[str, torch.Tensor], idx: torch.Tensor, obs: torch.Tensor,
                ppo: PPOConfig, train: bool) -> tuple[torch.Tensor, torch.Tensor, float, float]:
    """The clipped surrogate (and entropy bonus) of one minibatch; if train, its backward and the actor's clipped
    gradient (else only the statistics, for a critic warm-up's report)."""
    with torch.set_grad_enabled(train):
        dist = policy.distribution(obs)
        log_prob, entropy = dist.log_prob(batch["u"][idx]).sum(-1), dist.entropy().sum(-1)
        adv = batch["advantages"][idx]
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        log_ratio = log_prob - batch["log_prob"][idx]
        ratio = log_ratio.exp()
        policy_loss = -torch.min(ratio * adv, ratio.clamp(1 - ppo.clip, 1 + ppo.clip) * adv).mean()
        entropy_mean = entropy.mean()
    if train:
        loss = policy_loss - ppo.entropy_coef * entropy_mean
        _check_finite(loss, "policy")
        loss.backward()
        nn.utils.clip_grad_norm_(policy.actor_parameters(), ppo.max_grad_norm)
    with torch.no_grad():
        kl = ((ratio - 1) - log_ratio).mean().item()
        clipped = ((ratio - 1).abs() > ppo.clip).float().mean().item()
    return policy_loss, entropy_mean, kl, clipped


def _critic_step(policy: ActorCritic, batch: dict[str, torch.Tensor], idx: torch.Tensor, critic_obs: torch.Tensor,
                 ppo: PPOConfig) -> torch.Tensor:
    """The value loss of one minibatch, its backward and the critic's clipped gradient."""
    value = policy.value(critic_obs)
    value_loss = 0.5 * (value - batch["returns"][idx]).pow(2).mean()
    _check_finite(value_loss, "value")
    value_loss.backward()
    nn.utils.clip_grad_norm_(policy.critic_parameters(), ppo.max_grad_norm)
    return value_loss


def _check_finite(loss: torch.Tensor, name: str) -> None:
    if not torch.isfinite(loss):
        raise TrainingDiverged(f"loss became {loss.item()} (the {name} loss)")
