"""A ResNet-18-encoder policy on the same 64x27 input: the paper's heavy comparison (Table 4).

torchvision cannot be installed beside the CPU torch build here, so the standard ResNet-18
(He et al. 2016: 7x7/2 stem, max-pool, four stages of two BasicBlocks, 64-512 channels, global
average pool) is written out; its 512 features feed the same FC 512 -> 256 -> actor head.
"""

from __future__ import annotations

import torch
import torch.nn as nn


class BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.down = None
        if stride != 1 or cin != cout:
            self.down = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = torch.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        return torch.relu(out + (x if self.down is None else self.down(x)))


class ResNet18Actor(nn.Module):
    """Preprocessed frame (N x 1 x 27 x 64) -> (v, w), like DeterministicActor."""

    def __init__(self, v_max: float = 0.22, w_max: float = 0.5, in_channels: int = 1):
        super().__init__()
        layers: list[nn.Module] = [nn.Conv2d(in_channels, 64, 7, 2, 3, bias=False), nn.BatchNorm2d(64), nn.ReLU(),
                                   nn.MaxPool2d(3, 2, 1)]
        cin = 64
        for cout, stride in ((64, 1), (128, 2), (256, 2), (512, 2)):
            layers += [BasicBlock(cin, cout, stride), BasicBlock(cout, cout, 1)]
            cin = cout
        layers += [nn.AdaptiveAvgPool2d(1), nn.Flatten()]
        self.encoder = nn.Sequential(*layers)
        self.head = nn.Sequential(nn.Linear(512, 512), nn.ReLU(), nn.Linear(512, 256), nn.ReLU(), nn.Linear(256, 4))
        self.register_buffer("limits", torch.tensor([v_max, w_max]))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        t = torch.tanh(self.head(self.encoder(obs))[:, :2])
        return torch.stack([self.limits[0] * (t[:, 0] + 1) / 2, self.limits[1] * t[:, 1]], dim=1)
