"""SB3's DQN update and action choice with the same arithmetic in fewer calls, for tf2rl's DQN (`gaifo-paper`: one
update of a 256-batch after every env step, so the update's per-call overhead is much of a job's time).

`make_lean(model)` changes one DQN in place: its Q-network's forward pass calls each layer's torch function directly
(`lean_policy.run_layers`), its Adam updates all tensors in one `foreach` call (`lean_policy.LeanAdam`), its
gradient clipping is `sb3.clip_grad_norm` (torch's kernels without its grouping), and its `train` is SB3's
DQN.train without switching an MLP that has no dropout or batch norm between training and evaluation mode. Actions,
losses and weights are bit-identical to SB3's (tests/test_lean_policy.py and tests/test_gaifo.py train both and
compare the weights).
Written by hand because SB3 has no lighter path and torch.compile would not keep the floats.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import DQN
from stable_baselines3.common.preprocessing import is_image_space
from torch import nn

from algorithms.common.lean_policy import LeanAdam, run_layers
from algorithms.common.sb3 import clip_grad_norm


def q_values(q_net: nn.Module, observations: torch.Tensor) -> torch.Tensor:
    """QNetwork.forward: the features extractor on the float observations (preprocess_obs of a Box), then the MLP."""
    return run_layers(q_net.q_net, q_net.features_extractor.forward(observations.float()))


def make_lean(model: DQN) -> None:
    """Give `model` the lean update and action choice, in place, before it has trained (its Adam has no state).
    Only for what `q_values` computes as SB3 does: a Box observation that is not an image (SB3's preprocessing is
    then `.float()`) and plain layers, in the features extractor too (training mode is never switched)."""
    policy = model.policy
    plain = (nn.Linear, nn.ReLU, nn.Tanh, nn.Flatten, nn.Sequential)
    modules = [
        *(m for net in (policy.q_net, policy.q_net_target) for m in net.features_extractor.modules()),
        *policy.q_net.q_net.modules(),
        *policy.q_net_target.q_net.modules(),
    ]
    extractors = (policy.q_net.features_extractor, policy.q_net_target.features_extractor)
    space = model.observation_space
    if (
        type(policy.optimizer) is not torch.optim.Adam
        or not isinstance(space, gym.spaces.Box)
        or is_image_space(space)
        or not all(isinstance(m, plain) for m in modules if m not in extractors)
    ):
        return  # another optimiser, observation or layer: SB3's own path
    kwargs = policy.optimizer_kwargs or {}
    policy.optimizer = LeanAdam(policy.q_net.parameters(), lr=model.lr_schedule(1), **kwargs)
    q_net = policy.q_net
    q_net._predict = lambda obs, deterministic=True: q_values(q_net, obs).argmax(dim=1).reshape(-1)
    model.train = lambda gradient_steps, batch_size=100: train(model, gradient_steps, batch_size)


def train(model: DQN, gradient_steps: int, batch_size: int) -> None:
    """DQN.train (stable_baselines3/dqn/dqn.py) with the same arithmetic; see the module's docstring."""
    policy = model.policy
    model._update_learning_rate(policy.optimizer)
    parameters = list(policy.q_net.parameters())
    losses = []
    for _ in range(gradient_steps):
        replay_data = model.replay_buffer.sample(batch_size, env=model._vec_normalize_env)  # type: ignore[union-attr]
        discounts = replay_data.discounts if replay_data.discounts is not None else model.gamma
        with torch.no_grad():
            next_q_values, _ = q_values(policy.q_net_target, replay_data.next_observations).max(dim=1)
            next_q_values = next_q_values.reshape(-1, 1)
            target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values
        current_q_values = q_values(policy.q_net, replay_data.observations)
        current_q_values = torch.gather(current_q_values, dim=1, index=replay_data.actions.long())
        loss = F.smooth_l1_loss(current_q_values, target_q_values)
        losses.append(loss.item())
        policy.optimizer.zero_grad()
        loss.backward()
        clip_grad_norm(parameters, model.max_grad_norm)
        policy.optimizer.step()
    model._n_updates += gradient_steps
    model.logger.record("train/n_updates", model._n_updates, exclude="tensorboard")
    model.logger.record("train/loss", np.mean(losses))
