"""Adversarial imitation from observation with a discriminator loss of its own (WAIfO's Wasserstein critic, DIFO's
diffusion classifier), on imitation's GAIL trainer: everything but the discriminator step stays imitation's, and
`gaifo`'s machinery (stride-matched pairs, absorbing pairs, replay relabelling for off-policy learners) is shared."""

from __future__ import annotations

from typing import Any

import torch


def loss_trainer() -> type:
    """A subclass of imitation's GAIL whose discriminator step minimises `self.discriminator_loss(batch)`; the
    subclass defines it (returning the loss and its accuracies) and may override `reward_train`."""
    from imitation.algorithms.adversarial.gail import GAIL

    class LossTrainer(GAIL):
        def discriminator_loss(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
            raise NotImplementedError

        def train_disc(self, *, expert_samples: Any = None, gen_samples: Any = None) -> dict[str, float]:
            """One step of the discriminator on demo_batch_size expert and agent samples (imitation's batches)."""
            self._disc_opt.zero_grad()
            (batch,) = self._make_disc_train_batches(gen_samples=gen_samples, expert_samples=expert_samples)
            loss, stats = self.discriminator_loss(batch)
            loss.backward()
            self._disc_opt.step()
            self._disc_step += 1
            return {"disc_loss": float(loss.detach()), **stats}

    return LossTrainer


def accuracies(scores: torch.Tensor, expert: torch.Tensor) -> dict[str, float]:
    """How often a score above 0 says expert: overall, on the expert's samples and on the agent's."""
    said = scores > 0
    return {
        "disc_acc": float((said == expert).float().mean()),
        "disc_acc_expert": float(said[expert].float().mean()),
        "disc_acc_gen": float((~said[~expert]).float().mean()),
    }
