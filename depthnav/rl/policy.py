"""The paper's actor-critic: two conv layers (each ReLU + max-pool), FC 512 and 256, separate heads.

Choices the paper leaves open, and why:
- Channels 8 and 16, kernels 5x5 (stride 2) and 3x3: the smallest trunk that still sees a 64x27
  frame at two scales; 16/32 channels doubled the PPO update's cost (43 vs 21 ms per 256-sample
  minibatch, one thread) for no gain the paper reports. Flatten size (384) comes from a dummy pass.
- Actor and critic are two networks of this same architecture with no shared parameters. The paper
  trains them with learning rates 300x apart (1e-5, 3e-3); a shared trunk would be driven almost
  entirely by the value loss at 3e-3. Gradient norms are clipped per network for the same reason.
- The actor head's 4 outputs are the means and stds of two Gaussians over pre-squash values u.
  Actions are a = (v, w) = (v_min + (v_max - v_min) * (tanh(u_v) + 1) / 2, w_max * tanh(u_w)): always inside
  the robot's ranges (v_min = 0 unless the task has a reverse gear), with log p(a) = log N(u) - sum log|da/du|
  (the change of variables). PPO's ratio only needs log N(u) (the Jacobian cancels), but log_prob_action()
  returns the true density.
  The entropy bonus uses the Gaussian entropy of u (the squashed one has no closed form).
- Evaluation uses the means: a = squash(mean).
- An asymmetric critic (`ppo.critic: privileged`, Pinto et al. 2017) is the FC trunk on the teacher's
  observation (`critic_shape`, map ranges) instead of a CNN on the frame: the value may use what the actor
  cannot see, because only the actor is deployed.
"""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from ..config.schema import NetworkConfig

LOG_STD_FLOOR = 1e-3
torch.distributions.Distribution.set_default_validate_args(False)  # argument checks cost more than the math here


def conv_trunk(net: NetworkConfig, input_shape: tuple[int, ...]) -> tuple[nn.Sequential, int]:
    """Conv -> ReLU -> max-pool, twice, then FC 512 -> 256; returns the trunk and the flatten size.

    The pool runs before the ReLU: max and ReLU commute (both monotone), so values and gradients are the same to
    the bit, and the ReLU and its backward touch a quarter of the pixels (a 256-sample PPO minibatch's forward and
    backward of the one-channel trunk: 44 -> 23 ms on one thread).

    A flat input (the privileged teacher's ranges) gets the same FC layers without the convolutions.
    """
    if len(input_shape) == 1:
        return nn.Sequential(nn.Linear(input_shape[0], net.fc1), nn.ReLU(), nn.Linear(net.fc1, net.fc2), nn.ReLU()), input_shape[0]
    k1, k2 = net.conv1_kernel, net.conv2_kernel
    convs = nn.Sequential(
        nn.Conv2d(input_shape[0], net.conv1_channels, k1, net.conv1_stride, k1 // 2), nn.MaxPool2d(2), nn.ReLU(),
        nn.Conv2d(net.conv1_channels, net.conv2_channels, k2, 1, k2 // 2), nn.MaxPool2d(2), nn.ReLU(),
        nn.Flatten(),
    )
    with torch.no_grad():
        flat = convs(torch.zeros(1, *input_shape)).shape[1]
    trunk = nn.Sequential(convs, nn.Linear(flat, net.fc1), nn.ReLU(), nn.Linear(net.fc1, net.fc2), nn.ReLU())
    return trunk, flat


class ActorCritic(nn.Module):
    """Actor (4 outputs: mean and std of v and w, before squashing) and critic (1 output)."""

    def __init__(self, net: NetworkConfig, input_shape: tuple[int, ...], v_max: float, w_max: float,
                 critic_shape: tuple[int, ...] | None = None, v_min: float = 0.0):
        super().__init__()
        self.input_shape = tuple(input_shape)
        self.critic_shape = tuple(critic_shape) if critic_shape is not None else self.input_shape
        self.asymmetric = self.critic_shape != self.input_shape
        self.actor_trunk, self.flatten_size = conv_trunk(net, self.input_shape)
        self.critic_trunk, _ = conv_trunk(net, self.critic_shape)
        self.actor_head = nn.Linear(net.fc2, 4)
        self.critic_head = nn.Linear(net.fc2, 1)
        self.register_buffer("v_max", torch.tensor(float(v_max)))
        self.register_buffer("w_max", torch.tensor(float(w_max)))
        # from the config, not the weights: files written before the reverse gear have no such entry
        self.register_buffer("v_min", torch.tensor(float(v_min)), persistent=False)
        with torch.no_grad():  # small initial means (v ~ (v_min + v_max) / 2, w ~ 0), std ~ init_std
            self.actor_head.weight.mul_(0.01)
            self.actor_head.bias.zero_()
            self.actor_head.bias[2:] = math.log(math.expm1(net.init_std - LOG_STD_FLOOR))
            self.critic_head.weight.mul_(0.1)

    def actor_parameters(self) -> list[nn.Parameter]:
        return list(self.actor_trunk.parameters()) + list(self.actor_head.parameters())

    def critic_parameters(self) -> list[nn.Parameter]:
        return list(self.critic_trunk.parameters()) + list(self.critic_head.parameters())

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Normal:
        out = self.actor_head(self.actor_trunk(obs))
        return torch.distributions.Normal(out[:, :2], F.softplus(out[:, 2:]) + LOG_STD_FLOOR)

    def value(self, critic_obs: torch.Tensor) -> torch.Tensor:
        """V of the critic's observation: the frame itself, or the teacher's for an asymmetric critic."""
        return self.critic_head(self.critic_trunk(critic_obs)).squeeze(-1)

    def squash(self, u: torch.Tensor) -> torch.Tensor:
        """Pre-squash u -> (v, w) inside [v_min, v_max] x [-w_max, w_max]."""
        t = torch.tanh(u)
        return torch.stack([self.v_min + (self.v_max - self.v_min) * (t[:, 0] + 1) / 2, self.w_max * t[:, 1]], dim=1)

    def log_abs_det_jacobian(self, u: torch.Tensor) -> torch.Tensor:
        # d tanh(u)/du = 1 - tanh^2 = 4 / (e^u + e^-u)^2, written stably as 2 (log 2 - u - softplus(-2u))
        log_dtanh = 2 * (math.log(2) - u - F.softplus(-2 * u))
        scale = torch.log(torch.stack([(self.v_max - self.v_min) / 2, self.w_max]))
        return (log_dtanh + scale).sum(-1)

    def log_prob_action(self, obs: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        """True log-density of the squashed action squash(u) under the policy."""
        return self.distribution(obs).log_prob(u).sum(-1) - self.log_abs_det_jacobian(u)

    @torch.no_grad()
    def act(self, obs: torch.Tensor, deterministic: bool = False, critic_obs: torch.Tensor | None = None
            ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None]:
        """(action, pre-squash u, log N(u), value) for a batch; the value is None for an asymmetric
        critic given no critic_obs (driving needs the actor only)."""
        dist = self.distribution(obs)
        u = dist.mean if deterministic else dist.sample()
        if critic_obs is None and not self.asymmetric:
            critic_obs = obs
        value = None if critic_obs is None else self.value(critic_obs)
        return self.squash(u), u, dist.log_prob(u).sum(-1), value

    @torch.inference_mode()  # returns numpy, so no autograd bookkeeping at all (~10% of a batch-1 call; same values)
    def act_one(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """(v, w) of one observation from the actor alone (no critic pass, which `act` makes): the squashed
        mean, or a sample; the same actions `act` gives."""
        x = torch.from_numpy(obs[None])
        if deterministic:  # the mean without building the Normal, whose argument checks cost as much as the CNN
            return self.squash(self.actor_head(self.actor_trunk(x))[:, :2])[0].numpy()
        return self.squash(self.distribution(x).sample())[0].numpy()


class DeterministicActor(nn.Module):
    """The deployable part: preprocessed frame (N x 1 x 27 x 64) -> (v, w) from the Gaussian means."""

    def __init__(self, policy: ActorCritic):
        super().__init__()
        self.trunk, self.head = policy.actor_trunk, policy.actor_head  # shared, not copied: no critic
        self.squash = policy.squash

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.squash(self.head(self.trunk(obs))[:, :2])
