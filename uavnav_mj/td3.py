"""A leaner TD3 update for Stable-Baselines3: the twin critics as one batched module.

:class:`FastTD3` *is* SB3's ``TD3`` (same collection loop, callbacks, logger, save / load, replay
buffers) with two changes that cut the cost of an update on a CPU without changing the algorithm:

* :class:`BatchedTwinCritic` holds the ``n_critics`` Q-networks as stacked weight tensors and
  evaluates all of them with one ``baddbmm`` per layer instead of one ``Linear`` per critic per
  layer. Each critic is initialised exactly like ``nn.Linear`` (uniform in +-1/sqrt(fan_in)).
* :meth:`FastTD3.train` computes the same losses as SB3's TD3 (clipped double-Q target with
  target-policy smoothing; the sum of the critics' MSE; the delayed actor loss on Q1; Polyak
  averaging), but freezes the critic's parameters during the actor's backward pass (SB3
  computes, then discards, those gradients), averages the targets with one fused ``lerp`` and
  never synchronises on a Python float inside the loop.

``scripts/bench_train.py`` measures it against stock SB3 TD3 side by side.
"""

from __future__ import annotations

import math

import torch as th
import torch.nn.functional as F
from gymnasium import spaces
from stable_baselines3 import TD3
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.td3.policies import TD3Policy
from torch import nn


class BatchedTwinCritic(BaseModel):
    """``n_critics`` MLP Q-functions Q_k(s, a) evaluated together; SB3's ``ContinuousCritic`` interface."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        net_arch: list[int],
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
        n_critics: int = 2,
        share_features_extractor: bool = True,
    ) -> None:
        super().__init__(observation_space, action_space, features_extractor=features_extractor,
                         normalize_images=normalize_images)
        if activation_fn is not nn.ReLU:
            raise ValueError(f"BatchedTwinCritic supports activation_fn=nn.ReLU only, got {activation_fn!r}")
        self.share_features_extractor = share_features_extractor
        self.n_critics = n_critics
        dims = [features_dim + int(math.prod(action_space.shape)), *net_arch, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(dims[:-1], dims[1:]):
            bound = 1.0 / math.sqrt(fan_in)
            self.weights.append(nn.Parameter(th.empty(n_critics, fan_in, fan_out).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(th.empty(n_critics, 1, fan_out).uniform_(-bound, bound)))

    def _mlp(self, x: th.Tensor, k: int | None = None) -> th.Tensor:
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            if k is not None:
                w, b = w[k:k + 1], b[k:k + 1]
            x = th.baddbmm(b, x, w)
            if i < last:
                x = F.relu(x)
        return x

    def q_all(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """All critics, shape ``(n_critics, batch, 1)``."""
        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        x = th.cat([features, actions], dim=1)
        return self._mlp(x.unsqueeze(0).expand(self.n_critics, -1, -1))

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        return tuple(self.q_all(obs, actions).unbind(0))

    def q1_forward(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        with th.no_grad():
            features = self.extract_features(obs, self.features_extractor)
        return self._mlp(th.cat([features, actions], dim=1).unsqueeze(0), k=0)[0]


class FastTD3Policy(TD3Policy):
    """SB3's TD3 policy with the critics in one :class:`BatchedTwinCritic`, and the fused Adam kernel
    (one kernel per step instead of a dozen per parameter tensor) unless other optimizer kwargs are given."""

    def __init__(self, *args, optimizer_kwargs: dict | None = None, **kwargs) -> None:
        if optimizer_kwargs is None and kwargs.get("optimizer_class", th.optim.Adam) is th.optim.Adam:
            optimizer_kwargs = {"fused": True}
        super().__init__(*args, optimizer_kwargs=optimizer_kwargs, **kwargs)

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> BatchedTwinCritic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return BatchedTwinCritic(**critic_kwargs).to(self.device)


class FastTD3(TD3):
    """SB3 TD3 with the batched critic and a leaner update (see the module docstring)."""

    policy_aliases = {"MlpPolicy": FastTD3Policy}  # noqa: RUF012 (SB3 declares it a ClassVar)

    def _setup_model(self) -> None:
        super()._setup_model()
        if self.critic_batch_norm_stats or self.actor_batch_norm_stats:
            raise ValueError("FastTD3 does not support batch-norm layers")

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        critic_params = list(self.critic.parameters())
        critic_target_params = list(self.critic_target.parameters())
        actor_params = list(self.actor.parameters())
        actor_target_params = list(self.actor_target.parameters())
        n_critics = self.critic.n_critics
        critic_losses, actor_losses = [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            discounts = data.discounts if data.discounts is not None else self.gamma
            with th.no_grad():
                noise = th.randn_like(data.actions).mul_(self.target_policy_noise)
                noise.clamp_(-self.target_noise_clip, self.target_noise_clip)
                next_actions = (self.actor_target(data.next_observations) + noise).clamp_(-1.0, 1.0)
                next_q = self.critic_target.q_all(data.next_observations, next_actions).amin(dim=0)
                target_q = data.rewards + (1.0 - data.dones) * discounts * next_q
            current_q = self.critic.q_all(data.observations, data.actions)
            # = sum over critics of F.mse_loss(Q_k, target), as in SB3
            critic_loss = F.mse_loss(current_q, target_q.unsqueeze(0).expand_as(current_q)) * n_critics
            self.critic.optimizer.zero_grad(set_to_none=True)
            critic_loss.backward()
            self.critic.optimizer.step()
            critic_losses.append(critic_loss.detach())

            if self._n_updates % self.policy_delay == 0:
                for p in critic_params:
                    p.requires_grad_(False)
                actor_loss = -self.critic.q1_forward(data.observations, self.actor(data.observations)).mean()
                self.actor.optimizer.zero_grad(set_to_none=True)
                actor_loss.backward()
                self.actor.optimizer.step()
                for p in critic_params:
                    p.requires_grad_(True)
                actor_losses.append(actor_loss.detach())
                with th.no_grad():
                    th._foreach_lerp_(critic_target_params, critic_params, self.tau)
                    th._foreach_lerp_(actor_target_params, actor_params, self.tau)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if actor_losses:
            self.logger.record("train/actor_loss", th.stack(actor_losses).mean().item())
        self.logger.record("train/critic_loss", th.stack(critic_losses).mean().item())
