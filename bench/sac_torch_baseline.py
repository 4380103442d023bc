"""A bare SAC update in plain torch: the floor SB3's ``SAC.train()`` is compared with.

The networks are built to the sizes of a given SB3 SAC model (its actor's and
critic's layer widths, read off the model, so "the same networks" holds by
construction and :func:`parameter_count` checks it): a squashed-Gaussian actor
(``latent_pi`` MLP, ``mu`` and ``log_std`` heads), two Q networks and their Polyak
targets, an entropy coefficient learned against ``-dim(action)``, three Adam
optimizers at the model's learning rate. One update is what SB3's SAC does per
gradient step (entropy-coefficient loss, critic loss on the soft Bellman target
from the target critics, actor loss, Polyak update with ``tau``), on batches of
random tensors: no replay buffer, no logger, no Python bookkeeping, so the ratio
says what SB3's overhead costs on these small networks.
"""

from __future__ import annotations

import itertools
import time
from typing import Any


def _mlp(sizes: list[int], out: int | None) -> Any:
    import torch.nn as nn

    layers: list[Any] = []
    for a, b in itertools.pairwise(sizes):
        layers += [nn.Linear(a, b), nn.ReLU()]
    if out is not None:
        layers.append(nn.Linear(sizes[-1], out))
    return nn.Sequential(*layers)


def _widths(sequential: Any) -> list[int]:
    """Layer widths of an SB3 MLP: in_features of the first Linear, then every out_features."""
    import torch.nn as nn

    linear = [m for m in sequential if isinstance(m, nn.Linear)]
    return [linear[0].in_features, *(m.out_features for m in linear)]


class BareSAC:
    """SAC's networks and one update step, in plain torch (see the module docstring)."""

    def __init__(self, model: Any, device: str = "cpu") -> None:
        import copy

        import torch

        actor = model.actor
        pi = _widths(actor.latent_pi)
        q = _widths(model.critic.q_networks[0])
        self.obs_dim, self.act_dim, self.batch = pi[0], actor.mu.out_features, int(model.batch_size)
        self.gamma, self.tau = float(model.gamma), float(model.tau)
        self.device = torch.device(device)
        self.latent = _mlp(pi, None).to(self.device)
        self.mu = torch.nn.Linear(pi[-1], self.act_dim).to(self.device)
        self.log_std = torch.nn.Linear(pi[-1], self.act_dim).to(self.device)
        self.critics = torch.nn.ModuleList([_mlp(q[:-1], 1) for _ in model.critic.q_networks]).to(self.device)
        self.targets = copy.deepcopy(self.critics)
        self.targets.requires_grad_(False)
        self.log_alpha = torch.zeros(1, device=self.device, requires_grad=True)
        self.target_entropy = -float(self.act_dim)
        lr = float(model.lr_schedule(1.0))
        actor_params = [*self.latent.parameters(), *self.mu.parameters(), *self.log_std.parameters()]
        self.actor_opt = torch.optim.Adam(actor_params, lr=lr)
        self.critic_opt = torch.optim.Adam(self.critics.parameters(), lr=lr)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=lr)

    def parameter_count(self) -> tuple[int, int]:
        """(actor, critic) trainable parameters: equal to the SB3 model's when the sizes match."""
        actor = sum(p.numel() for m in (self.latent, self.mu, self.log_std) for p in m.parameters())
        return actor, sum(p.numel() for p in self.critics.parameters())

    def _act(self, obs: Any) -> tuple[Any, Any]:
        import math

        import torch

        h = self.latent(obs)
        mean, log_std = self.mu(h), torch.clamp(self.log_std(h), -20.0, 2.0)
        std = log_std.exp()
        raw = mean + std * torch.randn_like(mean)
        action = torch.tanh(raw)
        gauss = -0.5 * (((raw - mean) / std) ** 2 + 2 * log_std + math.log(2 * math.pi))
        log_prob = (gauss - torch.log(1.0 - action**2 + 1e-6)).sum(-1, keepdim=True)
        return action, log_prob

    def _q(self, nets: Any, obs: Any, action: Any) -> Any:
        import torch

        x = torch.cat([obs, action], dim=1)
        return torch.cat([net(x) for net in nets], dim=1)

    def update(self) -> None:
        """One gradient step of SAC on a batch of random tensors."""
        import torch
        import torch.nn.functional as F

        b, dev = self.batch, self.device
        obs, next_obs = torch.randn(b, self.obs_dim, device=dev), torch.randn(b, self.obs_dim, device=dev)
        actions = torch.rand(b, self.act_dim, device=dev) * 2 - 1
        rewards, dones = torch.randn(b, 1, device=dev), torch.zeros(b, 1, device=dev)

        pi, log_prob = self._act(obs)
        alpha_loss = -(self.log_alpha * (log_prob + self.target_entropy).detach()).mean()
        self.alpha_opt.zero_grad()
        alpha_loss.backward()
        self.alpha_opt.step()
        alpha = self.log_alpha.detach().exp()

        with torch.no_grad():
            next_pi, next_log_prob = self._act(next_obs)
            next_q = self._q(self.targets, next_obs, next_pi).min(dim=1, keepdim=True).values
            target = rewards + (1 - dones) * self.gamma * (next_q - alpha * next_log_prob)
        current = self._q(self.critics, obs, actions)
        critic_loss = 0.5 * sum(F.mse_loss(current[:, i : i + 1], target) for i in range(current.shape[1]))
        self.critic_opt.zero_grad()
        critic_loss.backward()  # type: ignore[union-attr]
        self.critic_opt.step()

        q_pi = self._q(self.critics, obs, pi).min(dim=1, keepdim=True).values
        actor_loss = (alpha * log_prob - q_pi).mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()

        with torch.no_grad():
            for p, t in zip(self.critics.parameters(), self.targets.parameters(), strict=True):
                t.mul_(1 - self.tau).add_(p, alpha=self.tau)

    def updates_per_s(self, updates: int, warmup: int = 20) -> float:
        """Gradient steps per CPU second (process time) over ``updates`` steps after a warm-up."""
        for _ in range(warmup):
            self.update()
        t0 = time.process_time()
        for _ in range(updates):
            self.update()
        return updates / (time.process_time() - t0)


def sb3_parameter_count(model: Any) -> tuple[int, int]:
    """(actor, critic) trainable parameters of an SB3 SAC model."""
    actor = sum(p.numel() for p in model.actor.parameters())
    return actor, sum(p.numel() for p in model.critic.parameters())


__all__ = ["BareSAC", "sb3_parameter_count"]
