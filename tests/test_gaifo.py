"""`gaifo`: k-step agent pairs, no expert action reaching it, determinism, and learning on a tiny env."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from algorithms.gaifo import GAIfO, StridedObservation
from benchmark.execution.harness import run_job
from benchmark.suites.spec import Job, load_suite
from tests.conftest import train_here, trained_state
from tests.toy_envs import Clock


def test_the_discriminator_sees_k_step_agent_pairs() -> None:
    env = StridedObservation(Clock(truncate_at=6), stride=3)
    first, _ = env.reset()
    observations = [first] + [env.step(0)[0] for _ in range(6)]
    # [s_t, s_t-3], s_0 standing in until t reaches 3; imitation's next_obs is exactly this pair
    assert [o.tolist() for o in observations] == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 1], [5, 2], [6, 3]]


SUITE = """\
name: gaifo
seeds: [0]
evaluation: {{every: 256, episodes: 2}}
tasks:
  - {{domain: {domain}, budget: {budget}, {horizon}demonstrations: {{trajectories: 1, subsample: {k}}}}}
algorithms:
  gaifo: {{params: {{learner: PPO, hyperparameters: {{n_steps: 128, batch_size: 64, learning_rate: 1.0e-3}}}}}}
"""


def gaifo_job(tmp_path: Path, datasets: Path | None = None, **fields: object) -> Job:
    values = {"domain": "mountain-car", "budget": 512, "horizon": "", "k": 10, **fields}
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.format(**values))
    return load_suite(path, datasets).jobs[0]


def test_the_placeholder_expert_action_changes_nothing(tmp_path: Path) -> None:
    """D never reads the expert's (placeholder) action: the trained discriminator and policy are bit-identical
    whatever it is; another seed gives other weights, so the comparison can fail."""
    job = gaifo_job(tmp_path)
    states = []
    for placeholder, seed in ((0, 0), (2, 0), (0, 1)):
        spec = {**job.spec, "seed": seed, "params": {**job.spec["params"], "placeholder_action": placeholder}}
        states.append(trained_state(train_here(Job(job.suite, spec))))
    assert torch.equal(states[0], states[1])
    assert not torch.equal(states[0], states[2])


@pytest.mark.slow
def test_gaifo_learns_to_walk_the_chain(tmp_path: Path, chain_datasets: Path) -> None:
    job = gaifo_job(tmp_path, chain_datasets, domain="BenchChain-v0", budget=6144, horizon="horizon: 30, ", k=1)
    job = Job(job.suite, {**job.spec, "evaluation": {"every": 6144, "episodes": 5}})
    outcome = run_job(job, chain_datasets)
    assert outcome.status == "done"
    assert np.median([r["scaled_return"] for r in outcome.rows]) >= 0.9


@pytest.mark.parametrize("reward", ["-log(1-D)", "log D"])
def test_an_off_policy_learner_samples_rewards_of_the_current_discriminator(
    reward: str, tmp_path: Path, chain_datasets: Path
) -> None:
    job = gaifo_job(tmp_path, chain_datasets, domain="BenchChain-v0", budget=2500, horizon="horizon: 30, ", k=1)
    dqn = {"learner": "DQN", "reward": reward, "hyperparameters": {"learning_starts": 100}}
    trainer = train_here(Job(job.suite, {**job.spec, "params": dqn}), chain_datasets).trainer
    buffer = trainer.gen_algo.replay_buffer
    assert trainer.gen_train_timesteps == 1000  # rounds of 1000 steps, not imitation's one-step default
    batch = buffer.sample(256)
    logits = trainer._reward_net(*trainer._reward_net.preprocess(
        batch.observations.numpy(), batch.actions.numpy()[:, 0], batch.next_observations.numpy(),
        batch.dones.numpy()[:, 0],
    )).detach()  # fmt: skip
    expected = (
        torch.nn.functional.softplus(logits) if reward == "-log(1-D)" else torch.log(torch.sigmoid(logits) + 1e-8)
    )
    # D changed after every round, yet a sampled batch carries the last D's reward, not the one stored with it
    np.testing.assert_allclose(batch.rewards[:, 0].numpy(), expected.numpy(), rtol=1e-5, atol=1e-6)
    stored = buffer.rewards[:2500, 0]
    assert not np.allclose(
        stored[:1000],
        trainer.reward_train.predict_processed(
            buffer.observations[:1000, 0],
            buffer.actions[:1000, 0, 0],
            buffer.next_observations[:1000, 0],
            buffer.dones[:1000, 0],
        ),
    )  # fmt: skip  (what the first round stored is stale: the relabelling is what makes the batch current)


def test_the_papers_gaifo_pairs_1_step_agent_pairs_when_asked(tmp_path: Path, chain_datasets: Path) -> None:
    job = gaifo_job(tmp_path, chain_datasets, domain="BenchChain-v0", budget=256, horizon="horizon: 30, ", k=3)
    for stride, expected in (("matched", 3), ("one", 1)):
        spec = {**job.spec, "params": {**job.spec["params"], "agent_stride": stride}}
        env = train_here(Job(job.suite, spec), chain_datasets).trainer.venv.envs[0]
        while not isinstance(env, StridedObservation):
            env = env.env
        assert env._history.maxlen == expected + 1


def test_tf2rls_schedule_steps_the_discriminator_once_after_every_learner_update(
    tmp_path: Path, chain_datasets: Path
) -> None:
    """`interleaved`: as many discriminator steps as DQN gradient steps, one after each; `rounds` (imitation's):
    `disc_updates` per round of 1000 env steps, so the counts differ and the test can tell them apart."""
    job = gaifo_job(tmp_path, chain_datasets, domain="BenchChain-v0", budget=2500, horizon="horizon: 30, ", k=1)
    counts = {}
    for schedule in ("interleaved", "rounds"):
        params = {"learner": "DQN", "disc_schedule": schedule, "hyperparameters": {"learning_starts": 100}}
        trainer = train_here(Job(job.suite, {**job.spec, "params": params}), chain_datasets).trainer
        optimiser = trainer._disc_opt
        steps = {int(optimiser.state[p]["step"]) for p in trainer._reward_net.parameters()}
        counts[schedule] = (steps.pop(), trainer.gen_algo._n_updates)
    assert counts["interleaved"][0] == counts["interleaved"][1] == (2500 - 100) // 4  # SB3's DQN: train_freq 4
    assert counts["rounds"][0] == 2 * 2  # two rounds past the warm-up before the budget ends, 2 steps each


def test_the_discriminator_starts_as_keras_dense_layers_when_asked() -> None:
    from types import SimpleNamespace

    import gymnasium as gym
    from pydantic import ValidationError

    from algorithms.gaifo import GAIfOParams

    spaces = SimpleNamespace(observation_space=gym.spaces.Box(-1, 1, (4,)), action_space=gym.spaces.Discrete(3))
    for init in ("glorot", "torch"):
        net = GAIfO.discriminator(SimpleNamespace(params=GAIfOParams(disc_init=init)), spaces)
        first, *_ = [m for m in net.modules() if isinstance(m, torch.nn.Linear)]
        glorot_bound = (6 / (first.in_features + first.out_features)) ** 0.5  # torch's is 1 / sqrt(4) = 0.5
        within = float(first.weight.abs().max()) <= glorot_bound
        zero_biases = all(not m.bias.any() for m in net.modules() if isinstance(m, torch.nn.Linear))
        assert within == zero_biases == (init == "glorot")
    with pytest.raises(ValidationError, match="needs an off-policy learner"):
        GAIfOParams.model_validate({"learner": "PPO", "disc_schedule": "interleaved"})


@pytest.mark.parametrize("schedule", ["rounds", "interleaved"])
def test_the_lean_update_and_discriminator_step_are_sb3s_and_imitations_bit_for_bit(
    schedule: str, tmp_path: Path, chain_datasets: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """gaifo-paper's lean DQN (algorithms/common/lean_dqn.py), LeanAdam for D and the lean GAIL step against SB3's DQN,
    torch's Adam and imitation's train_disc: the same discriminator statistics and trained weights (trained in this
    process, where the test can swap the lean parts out)."""
    from imitation.algorithms.adversarial.gail import GAIL

    import algorithms.gaifo as gaifo
    from algorithms.common.lean_policy import LeanAdam

    job = gaifo_job(tmp_path, chain_datasets, domain="BenchChain-v0", budget=2000, horizon="horizon: 30, ", k=1)
    params = {"disc_schedule": schedule, "hyperparameters": {"learning_starts": 500, "buffer_size": 5000}}
    job = Job(job.suite, {**job.spec, "algorithm": "gaifo-paper", "params": params})
    lean_steps = []
    lean_step = gaifo.gail_discriminator_step
    monkeypatch.setattr(gaifo, "gail_discriminator_step", lambda *args: lean_steps.append(1) or lean_step(*args))
    lean = train_here(job, chain_datasets)
    assert len(lean_steps) > 100  # the lean step ran, not imitation's train_disc
    assert isinstance(lean.trainer._disc_opt, LeanAdam)
    assert isinstance(lean.trainer.gen_algo.policy.optimizer, LeanAdam)
    monkeypatch.setattr(gaifo, "make_lean", lambda model: None)
    monkeypatch.setattr(gaifo, "LeanAdam", torch.optim.Adam)
    monkeypatch.setattr(
        gaifo, "gail_discriminator_step", lambda t, e, g: GAIL.train_disc(t, expert_samples=e, gen_samples=g)
    )
    plain = train_here(job, chain_datasets)
    assert type(plain.trainer._disc_opt) is torch.optim.Adam
    assert lean.logged == plain.logged and len(lean.logged) >= 8
    assert torch.equal(trained_state(lean), trained_state(plain))
