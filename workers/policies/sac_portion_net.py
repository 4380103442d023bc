"""The network of ``sac-portion-v1``: a small CNN over the depth view fused with the two weights.

The paper (Fig. 14) extracts visual features with an ImageNet-pretrained ResNet-50
and fuses them with w_grasp and w_tray through linear layers. Pretrained weights
cannot be downloaded here and a ResNet-50 costs seconds per SAC update on a CPU,
so this is a three-layer CNN trained from scratch (about 30k parameters) over the
2 x 24 x 32 depth-and-mask image, fused the same way.

Module-level torch import: this module is imported only to train or load the
policy (SB3 stores the class by its import path in the model zip).
"""

from __future__ import annotations

from typing import Any

import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class DepthWeightsExtractor(BaseFeaturesExtractor):
    """``image`` (uint8, scaled to [0, 1] by SB3) through a CNN, ``weights`` through a linear layer.

    Args:
        observation_space: the env's Dict space (``image``, ``weights``).
        image_features: width of the CNN's output layer.
        weight_features: width of the weights' layer.
    """

    def __init__(self, observation_space: spaces.Dict, image_features: int = 64, weight_features: int = 16) -> None:
        super().__init__(observation_space, features_dim=image_features + weight_features)
        image_shape = tuple(observation_space["image"].shape or ())
        weights_shape = tuple(observation_space["weights"].shape or ())
        channels = int(image_shape[0])
        self.cnn = nn.Sequential(
            nn.Conv2d(channels, 16, kernel_size=5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(16, 32, kernel_size=3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(32, 32, kernel_size=3, stride=1, padding=1), nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            n_flat = int(self.cnn(torch.zeros(1, *image_shape)).shape[1])
        self.image_head = nn.Sequential(nn.Linear(n_flat, image_features), nn.ReLU())
        self.weights_head = nn.Sequential(nn.Linear(int(weights_shape[0]), weight_features), nn.ReLU())

    def forward(self, observations: dict[str, Any]) -> torch.Tensor:
        image = self.image_head(self.cnn(observations["image"].float()))
        return torch.cat([image, self.weights_head(observations["weights"].float())], dim=1)


__all__ = ["DepthWeightsExtractor"]
