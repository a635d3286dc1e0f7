"""SB3's actor-critic MLP policy for Discrete actions, with the same arithmetic in fewer calls.

With one observation per step, a PPO step's forward pass is mostly per-call overhead, not arithmetic: nn.Module's
call machinery around every layer and torch.distributions' Categorical (its object, its argument checks). This
policy runs the same torch operations on the same tensors in the same order, calling the layers' own `forward`
and the Categorical's formulas directly, so actions, values, log-probabilities, entropies and their gradients are
bit-identical to `ActorCriticPolicy`'s (tests/test_lean_policy.py trains both and compares every weight), and every
row a job stores is the same. Written by hand because SB3 has no lighter path and torch.compile would not keep the
floats (it fuses pointwise operations into its own kernels).
"""

from __future__ import annotations

import gymnasium as gym
import torch
import torch.nn.functional as F
from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn


def run_layers(module: nn.Module, x: torch.Tensor) -> torch.Tensor:
    """module(x) without nn.Module.__call__'s hook handling (SB3 registers no hooks); Sequential layer by layer."""
    if isinstance(module, nn.Sequential):
        for layer in module:
            x = layer.forward(x)
        return x
    return module.forward(x)


def _log_prob(log_probs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """torch.distributions.Categorical.log_prob without its checks: log_probs (batch x n), actions (batch,)."""
    index, log_pmf = torch.broadcast_tensors(actions.long().unsqueeze(-1), log_probs)
    return log_pmf.gather(-1, index[..., :1]).squeeze(-1)


class LeanCategoricalPolicy(ActorCriticPolicy):
    """ActorCriticPolicy for a Discrete action space and an MLP over Box observations, as SB3 builds it."""

    def __init__(self, observation_space: gym.spaces.Space, action_space: gym.spaces.Space, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        if not isinstance(action_space, gym.spaces.Discrete) or not isinstance(observation_space, gym.spaces.Box):
            raise TypeError("LeanCategoricalPolicy needs Box observations and a Discrete action space")
        super().__init__(observation_space, action_space, *args, **kwargs)

    def _latents(self, obs: torch.Tensor, critic: bool = True) -> tuple[torch.Tensor, torch.Tensor | None]:
        """extract_features and mlp_extractor: (latent_pi, latent_vf), latent_vf None unless `critic`."""
        obs = obs.float()  # preprocess_obs of a Box
        if self.share_features_extractor:
            pi = vf = self.features_extractor.forward(obs)
        else:
            pi = self.pi_features_extractor.forward(obs)
            vf = self.vf_features_extractor.forward(obs) if critic else None
        latent_pi = run_layers(self.mlp_extractor.policy_net, pi)
        return latent_pi, run_layers(self.mlp_extractor.value_net, vf) if critic else None

    def _log_probs(self, latent_pi: torch.Tensor) -> torch.Tensor:
        """Categorical(logits=...).logits: the action net's logits, normalised."""
        logits = run_layers(self.action_net, latent_pi)
        return logits - logits.logsumexp(dim=-1, keepdim=True)

    def forward(self, obs: torch.Tensor, deterministic: bool = False) -> tuple[torch.Tensor, ...]:
        latent_pi, latent_vf = self._latents(obs)
        values = run_layers(self.value_net, latent_vf)
        log_probs = self._log_probs(latent_pi)
        probs = F.softmax(log_probs, dim=-1)
        if deterministic:
            actions = torch.argmax(probs, dim=1)
        else:  # Categorical.sample
            actions = torch.multinomial(probs.reshape(-1, probs.shape[-1]), 1, True).T.reshape(probs.shape[:-1])
        return actions.reshape((-1, *self.action_space.shape)), values, _log_prob(log_probs, actions)

    def evaluate_actions(self, obs: torch.Tensor, actions: torch.Tensor) -> tuple[torch.Tensor, ...]:
        latent_pi, latent_vf = self._latents(obs)
        log_probs = self._log_probs(latent_pi)
        log_prob = _log_prob(log_probs, actions)
        values = run_layers(self.value_net, latent_vf)
        probs = F.softmax(log_probs, dim=-1)
        entropy = -(torch.clamp(log_probs, min=torch.finfo(log_probs.dtype).min) * probs).sum(-1)  # Categorical's
        return values, log_prob, entropy

    def _predict(self, observation: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        if not deterministic:
            return super()._predict(observation)
        latent_pi, _ = self._latents(observation, critic=False)
        return torch.argmax(F.softmax(self._log_probs(latent_pi), dim=-1), dim=1)  # CategoricalDistribution.mode
