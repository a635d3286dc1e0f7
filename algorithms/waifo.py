"""`waifo`: Wasserstein adversarial imitation from observation: `gaifo` with a Wasserstein critic on state pairs.

The critic f(s, s') is trained to score the expert's k-step pairs above the agent's, E_agent[f] - E_expert[f],
kept 1-Lipschitz by the gradient penalty of WGAN-GP (Gulrajani et al., NeurIPS 2017) on pairs interpolated between
the two; the policy's reward is f itself. Wasserstein adversarial imitation: Xiao et al., "Wasserstein adversarial
imitation learning", arXiv 1906.08113 (2019); from observation, as in the DIFO paper's WAIfO baseline (Huang et al.,
NeurIPS 2024). Pairs, stride, absorbing pairs and replay relabelling are `gaifo`'s.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from pydantic import Field

from algorithms.common.discriminators import accuracies, loss_trainer
from algorithms.gaifo import GAIfO, GAIfOParams
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float


class WAIfOParams(GAIfOParams):
    """GAIfO's parameters, with WGAN-GP's for the critic."""

    gp_weight: float = Field(10.0, ge=0)
    """Weight of the gradient penalty (WGAN-GP's lambda, 10)."""
    disc_lr: float = Field(1e-4, gt=0)
    """Adam learning rate of the critic (WGAN-GP: 1e-4)."""
    disc_betas: list[float] = Field(default_factory=lambda: [0.5, 0.9], min_length=2, max_length=2)
    """Adam's betas of the critic (WGAN-GP: 0.5 or 0, and 0.9)."""
    disc_updates: int = Field(5, ge=1)
    """Critic steps per round (WGAN-GP's n_critic, 5)."""

    search_space: ClassVar[dict[str, Dimension]] = {
        **GAIfOParams.search_space,
        "gp_weight": Float(1.0, 100.0, log=True),
    }
    """What `bench tune` searches (benchmark.execution.tuning)."""


def wasserstein_trainer(gp_weight: float) -> type:
    """imitation's GAIL with WGAN-GP's critic loss, and the critic's output as the policy's reward."""

    class WassersteinTrainer(loss_trainer()):  # type: ignore[misc]
        def discriminator_loss(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
            net, expert = self._reward_net, batch["labels_expert_is_one"].bool()
            pairs = batch["next_state"]  # [s_t+k, s_t]: the critic reads the pair only
            scores = net(batch["state"], batch["action"], pairs, batch["done"])
            loss = scores[~expert].mean() - scores[expert].mean()
            if gp_weight:
                mix = torch.rand(int(expert.sum()), 1)
                between = (mix * pairs[expert] + (1 - mix) * pairs[~expert]).requires_grad_(True)
                inside = net(batch["state"][expert], batch["action"][expert], between, batch["done"][expert])
                (gradient,) = torch.autograd.grad(inside.sum(), between, create_graph=True)
                loss = loss + gp_weight * ((gradient.norm(dim=1) - 1) ** 2).mean()
            centred = (scores - scores.mean()).detach()  # above the batch's mean: the critic says expert
            return loss, accuracies(centred, expert)

        @property
        def reward_train(self) -> Any:
            return self._reward_net

        @property
        def reward_test(self) -> Any:
            return self._reward_net

    return WassersteinTrainer


@register("waifo")
class WAIfO(GAIfO):
    """Wasserstein adversarial imitation from observation: a gradient-penalised critic of (s, s') is the reward."""

    Params = WAIfOParams

    @property
    def trainer_base(self) -> type:  # type: ignore[override]
        return wasserstein_trainer(self.params.gp_weight)
