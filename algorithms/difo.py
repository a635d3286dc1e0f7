"""`difo`: Diffusion Imitation from Observation (Huang, Yang, Lai, Wu, Sun, NeurIPS 2024, arXiv 2410.05429).

The discriminator is a conditional diffusion model of the next state: a denoiser eps(x_t, t, s, c) that predicts the
noise added to s' given the current state s and a label c, expert or agent. Its single-step denoising losses
L_c(s, s') = |eps - eps(x_t, t, s, c)|^2 approximate how likely each label makes the pair; the discriminator's logit
is (L_agent - L_expert) x logit_scale, trained with binary cross-entropy (weight `bce_weight`) plus, with weight
`mse_weight`, the denoising loss of each pair under its own label (the expert's samples; the agent's at
`agent_mse_weight`), and the policy's reward is -log(1 - D), GAIL's. Pairs, stride, absorbing pairs and replay
relabelling are `gaifo`'s.

Details the paper leaves open follow the authors' code (github.com/NTURobotLearningLab/DIFO, difo/difo/difo.py and
diffusion_nets/): a DDPM noise schedule of 1000 steps with linear betas from 1e-4 to 0.02; training timesteps drawn
from all 1000, reward timesteps from [250, 750); a denoiser of 4 ReLU layers of 64 with sinusoidal time and learned
label embeddings; bce_weight 1, mse_weight 0, agent weight 0 (their class defaults; their run configurations, which
may set others, are not in the repository). One difference, said: their MLP denoiser computes an embedding of s but
never passes it to the network, so it models s' given the label alone; ours conditions on s, as the paper describes.
"""

from __future__ import annotations

import math
from typing import Any

import torch
from pydantic import Field
from torch import nn

from algorithms.common.discriminators import accuracies, loss_trainer
from algorithms.gaifo import GAIfO, GAIfOParams
from benchmark.plugin.registry import register


class DIFOParams(GAIfOParams):
    """GAIfO's parameters, with the diffusion discriminator's."""

    diffusion_steps: int = Field(1000, ge=2)
    """Steps of the DDPM noise schedule (linear betas from 1e-4 to 0.02)."""
    reward_timesteps: list[int] = Field(default_factory=lambda: [250, 750], min_length=2, max_length=2)
    """[low, high): the timesteps a reward's denoising losses are drawn from (training draws from all)."""
    denoiser_hidden: list[int] = Field(default_factory=lambda: [64, 64, 64, 64])
    """Hidden layers of the denoiser (ReLU)."""
    embedding: int | None = Field(None, ge=2)
    """Width of the time and label embeddings; default 4 x the state's dimension."""
    logit_scale: float = Field(10.0, gt=0)
    """The discriminator's logit is (L_agent - L_expert) times this."""
    bce_weight: float = Field(1.0, ge=0)
    """Weight of the binary cross-entropy of the logits (the paper's lambda_BCE)."""
    mse_weight: float = Field(0.0, ge=0)
    """Weight of the denoising loss of each pair under its own label (the paper's lambda_MSE)."""
    agent_mse_weight: float = Field(0.0, ge=0)
    """Share of the agent's samples in that denoising loss (the expert's count fully)."""
    disc_lr: float = Field(1e-4, gt=0)
    """Adam learning rate of the diffusion model."""


class SinusoidalTime(nn.Module):
    """The diffusion timestep as sines and cosines of geometrically spaced frequencies (DDPM's embedding)."""

    def __init__(self, width: int) -> None:
        super().__init__()
        half = width // 2
        self.register_buffer("frequencies", torch.exp(-math.log(10_000) * torch.arange(half) / max(1, half - 1)))

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        angles = t.float()[:, None] * self.frequencies[None]
        return torch.cat([angles.sin(), angles.cos()], dim=-1)


def diffusion_discriminator(venv: Any, p: DIFOParams) -> Any:
    """imitation's RewardNet whose output is DIFO's logit for the pair in next_state ([s_t+k, s_t])."""
    from imitation.rewards.reward_nets import RewardNet

    class DiffusionDiscriminator(RewardNet):
        def __init__(self) -> None:
            super().__init__(venv.observation_space, venv.action_space)
            self.obs_dim = venv.observation_space.shape[0] // 2
            width = p.embedding or 4 * self.obs_dim
            self.time = SinusoidalTime(width)
            self.label = nn.Embedding(2, width)  # 0 agent, 1 expert
            layers: list[nn.Module] = []
            size = 2 * self.obs_dim + width  # noisy s', the condition s, the embedding
            for hidden in p.denoiser_hidden:
                layers += [nn.Linear(size, hidden), nn.ReLU()]
                size = hidden
            self.denoiser = nn.Sequential(*layers, nn.Linear(size, self.obs_dim))
            betas = torch.linspace(1e-4, 0.02, p.diffusion_steps)
            self.register_buffer("alphas_cumprod", torch.cumprod(1 - betas, dim=0))

        def denoising_loss(self, pairs: torch.Tensor, label: int) -> torch.Tensor:
            """Per pair: |eps - eps(x_t, t, s, label)|^2 averaged over dimensions, at a random t and noise."""
            following, current = pairs[:, : self.obs_dim], pairs[:, self.obs_dim :]
            low, high = (0, p.diffusion_steps) if self.training else p.reward_timesteps
            t = torch.randint(low, high, (len(pairs),))
            noise = torch.randn_like(following)
            kept = self.alphas_cumprod[t][:, None]
            noisy = kept.sqrt() * following + (1 - kept).sqrt() * noise
            labels = torch.full((len(pairs),), label, dtype=torch.long)
            embedding = self.time(t) + self.label(labels)
            predicted = self.denoiser(torch.cat([noisy, current, embedding], dim=-1))
            return ((predicted - noise) ** 2).mean(dim=-1)

        def losses(self, pairs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            return self.denoising_loss(pairs, 0), self.denoising_loss(pairs, 1)

        def forward(self, state: Any, action: Any, next_state: torch.Tensor, done: Any) -> torch.Tensor:
            """DIFO's logit for each pair in `next_state` ([s_t+k, s_t]).

            Args:
                state: unused (the pair is in next_state).
                action: unused.
                next_state: the pairs, batch x 2 obs_dim.
                done: unused.

            Returns:
                (L_agent - L_expert) x logit_scale, batch."""
            agent, expert = self.losses(next_state)
            return (agent - expert) * p.logit_scale

    return DiffusionDiscriminator()


def diffusion_trainer(p: DIFOParams) -> type:
    """imitation's GAIL whose discriminator step is DIFO's: BCE of the logits plus the weighted denoising loss."""

    class DiffusionTrainer(loss_trainer()):  # type: ignore[misc]
        def discriminator_loss(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
            expert = batch["labels_expert_is_one"].bool()
            agent_loss, expert_loss = self._reward_net.losses(batch["next_state"])
            logits = (agent_loss - expert_loss) * p.logit_scale
            loss = p.bce_weight * nn.functional.binary_cross_entropy_with_logits(logits, expert.float())
            if p.mse_weight:
                own = torch.where(expert, expert_loss, agent_loss * p.agent_mse_weight)
                loss = loss + p.mse_weight * own.mean()
            return loss, accuracies(logits.detach(), expert)

    return DiffusionTrainer


@register("difo")
class DIFO(GAIfO):
    """Diffusion imitation from observation: a conditional diffusion model of s' given s is the discriminator."""

    Params = DIFOParams

    @property
    def trainer_base(self) -> type:  # type: ignore[override]
        return diffusion_trainer(self.params)

    def discriminator(self, venv: Any) -> Any:
        return diffusion_discriminator(venv, self.params)
