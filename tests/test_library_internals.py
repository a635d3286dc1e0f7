"""What the project reaches for inside its libraries, pinned: if an upgrade of imitation or stable-baselines3 moves
one of these, this test names it, instead of a job failing deep inside training."""

from __future__ import annotations

import ast
import hashlib
import inspect
import textwrap
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from tests.conftest import ChainWalk, train_here


def test_sb3_internals_the_checkpoints_use() -> None:
    for cls in (PPO, DQN):
        model = cls(
            "MlpPolicy",
            DummyVecEnv([ChainWalk]),
            device="cpu",
            seed=0,
            **({"learning_starts": 10} if cls is DQN else {"n_steps": 32}),
        )
        names, _ = model._get_torch_save_params()  # algorithms/common/sb3.py: learner_state saves these
        assert "policy" in names, f"SB3 {cls.__name__}._get_torch_save_params() no longer lists the policy"
        if cls is DQN:
            assert hasattr(model, "_n_calls"), "SB3's DQN has no _n_calls (its target-update schedule)"
    buffer = model.replay_buffer
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts", "pos", "full"):
        assert hasattr(buffer, name), f"SB3's ReplayBuffer has no {name!r} (algorithms/common/sb3.py REPLAY_ARRAYS)"
    assert "replay_buffer_class" in inspect.signature(DQN.__init__).parameters  # gaifo's relabelling buffer


def test_imitation_internals_the_adversarial_algorithms_use() -> None:
    from imitation.algorithms.adversarial.common import AdversarialTrainer

    from algorithms.gaifo import GAIfO
    from benchmark.execution import conformance

    params = {"hyperparameters": {"n_steps": 64, "batch_size": 32}}
    (job,) = conformance.parse_suite(conformance.suite_text("gaifo", "mountain-car", 64, params), Path("x")).jobs
    algorithm = train_here(job)
    trainer = algorithm.trainer
    assert isinstance(algorithm, GAIfO)
    for name in ("_reward_net", "_disc_opt", "_gen_replay_buffer", "venv_wrapped", "_disc_step"):
        assert hasattr(trainer, name), f"imitation's AdversarialTrainer has no {name!r} any more (algorithms/gaifo.py)"
    assert hasattr(trainer.venv_wrapped, "reward_fn"), "imitation's RewardVecEnvWrapper has no reward_fn"
    for name in ("_make_disc_train_batches", "train_disc", "train_gen"):
        assert callable(getattr(AdversarialTrainer, name, None)), f"imitation's AdversarialTrainer.{name} is gone"
    batch = next(trainer._make_disc_train_batches())
    assert {"state", "action", "next_state", "done", "labels_expert_is_one"} <= set(batch), (
        "imitation's discriminator batches changed keys (algorithms/common/discriminators.py)"
    )
    assert np.array_equal(
        batch["labels_expert_is_one"].numpy()[: len(batch["state"]) // 2], np.ones(len(batch["state"]) // 2)
    )


def test_imitation_density_scores_the_state_it_is_given() -> None:
    pytest.importorskip("sklearn")
    from imitation.algorithms.density import DensityAlgorithm, DensityType

    assert DensityType.STATE_DENSITY in DensityType  # algorithms/density.py scores the pair reached
    assert "kernel_bandwidth" in inspect.signature(DensityAlgorithm.__init__).parameters


def _digest(function: object) -> str:
    """The function's syntax tree, without comments and formatting."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(function)))  # type: ignore[arg-type]
    return hashlib.sha256(ast.dump(tree).encode()).hexdigest()[:16]


def test_the_code_the_lean_learners_mirror_is_the_version_they_mirror() -> None:
    """algorithms/common/sb3.py's LeanRollouts repeats SB3 2.9's rollout loop and torch 2.13's gradient clipping, and
    LeanAdam calls torch's multi-tensor Adam: a changed original must be mirrored again (tests/test_lean_policy.py
    then shows whether the floats still agree)."""
    import torch
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
    from torch.nn.utils import clip_grad as clipping
    from torch.optim import adam

    mirrored = {
        "SB3's OnPolicyAlgorithm.collect_rollouts": (OnPolicyAlgorithm.collect_rollouts, "6b41963794d71e03"),
        "torch's clip_grad_norm_": (clipping.clip_grad_norm_, "d4a3bdf0c6559cb1"),
        "torch's _get_total_norm": (clipping._get_total_norm, "1aa42f1c80fa4663"),
        "torch's _clip_grads_with_norm_": (clipping._clip_grads_with_norm_, "b7aa1915cd3c293e"),
    }
    for name, (function, digest) in mirrored.items():
        assert _digest(function) == digest, f"{name} changed: mirror it again in algorithms/common/sb3.py"
    expected = "params grads exp_avgs exp_avg_sqs max_exp_avg_sqs state_steps grad_scale found_inf amsgrad has_complex"
    expected += " beta1 beta2 lr weight_decay eps maximize capturable differentiable decoupled_weight_decay"
    assert list(inspect.signature(adam._multi_tensor_adam).parameters) == expected.split(), "torch's Adam changed"
    assert torch.nn.utils.clip_grad_norm_ is clipping.clip_grad_norm_
