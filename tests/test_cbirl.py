"""CB-IRL: the Equality Net, the reward's semantics, batched == Algorithm 1, determinism, and a learning test."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from algorithms.cbirl.algorithm import CaseBaseRewardEnv
from algorithms.cbirl.equality_net import EqualityNet, PairCounts, sample_pairs, train_epochs
from algorithms.cbirl.reward import CaseBaseReward
from benchmark.execution.harness import run_job
from benchmark.suites.spec import load_suite
from tests.benchmarks.reference_reward import algorithm1_reward
from tests.conftest import train_here
from tests.toy_envs import Clock


def distance_net(sharpness: float = 10.0, offset: float = 5.0) -> EqualityNet:
    """A hand-built 1-D Equality Net: E(s1, s2) = sigmoid(offset - sharpness * |s1 - s2|) exactly."""
    net = EqualityNet(obs_dim=1, hidden_size=2)
    with torch.no_grad():
        net.first.weight.copy_(torch.tensor([[1.0, -1.0], [-1.0, 1.0]]))  # relu(s1 - s2), relu(s2 - s1)
        net.first.bias.zero_()
        net.rest[1].weight.copy_(torch.eye(2))
        net.rest[1].bias.zero_()
        net.rest[3].weight.fill_(-sharpness)
        net.rest[3].bias.fill_(offset)
    return net


CASES = [np.array([[0.0], [1.0], [2.0], [3.0]], np.float32), np.array([[10.0], [11.0]], np.float32)]


def reward_of(observations: list[float], tau: float = 0.01, mu: float = -0.1) -> list[float]:
    reward = CaseBaseReward(CASES, tau, mu)
    reward.refresh(distance_net())
    return reward(np.array(observations, np.float32)[:, None]).tolist()


def test_reward_is_the_normalised_position_of_the_most_similar_case_over_all_trajectories() -> None:
    assert reward_of([2.0, 3.0, 10.0, 11.05]) == pytest.approx([2 / 4, 3 / 4, 0 / 2, 1 / 2])


def test_reward_is_the_penalty_when_no_case_exceeds_tau() -> None:
    assert reward_of([5.5, 2.0], mu=-0.25) == pytest.approx([-0.25, 0.5])  # 2.5 from every case: E ~ 1e-9
    # at 0.4 from case 2, E = sigmoid(5 - 4) = 0.73: similar for tau 0.5, not for tau 0.8
    assert reward_of([2.4], tau=0.5) == pytest.approx([0.5])
    assert reward_of([2.4], tau=0.8) == pytest.approx([-0.1])


def wrapper_rewards(
    alpha: float, reward_every: int = 1, freeze_at: int = 100, start: float = 0.0, reset_progress: str = "reward"
) -> tuple[list[float], int]:
    """Rewards of one 4-step Clock episode through CaseBaseRewardEnv, and how many states Reward evaluated."""
    case_reward = CaseBaseReward(CASES, tau=0.01, mu=-0.1)
    case_reward.refresh(distance_net())
    evaluated: list[int] = []
    episodes: list[np.ndarray] = []

    def reward(observations: np.ndarray) -> np.ndarray:
        evaluated.append(len(observations))
        return case_reward(observations)

    params = SimpleNamespace(
        alpha=alpha, reward_every=reward_every, reset_progress=reset_progress, eval_episode_every=0
    )
    stub = SimpleNamespace(params=params, reward=reward, add_episode=episodes.append)
    clock = DummyVecEnv([lambda: Clock(truncate_at=4, freeze_at=freeze_at, start=start)])
    env = CaseBaseRewardEnv(clock, stub)  # type: ignore[arg-type]
    env.reset()
    rewards = [float(env.step(np.array([0]))[1][0]) for _ in range(4)]
    assert len(episodes) == 1 and len(episodes[0]) == 5  # the terminal state included
    return rewards, sum(evaluated)


def test_step_reward_is_r_post_minus_alpha_r_pre() -> None:
    progress = [1 / 4, 2 / 4, 3 / 4, -0.1]  # Reward of states 1, 2, 3, 4 (4 is 1 from every case: E ~ 0.007)
    assert wrapper_rewards(alpha=0)[0] == pytest.approx(progress)
    assert wrapper_rewards(alpha=1)[0] == pytest.approx(np.diff([0.0, *progress]).tolist())  # Reward(s_0) = 0
    # reward_every 2: Reward is recomputed at steps 2 and 4 and held in between
    assert wrapper_rewards(alpha=0, reward_every=2)[0] == pytest.approx([0.0, 2 / 4, 2 / 4, -0.1])


def test_r_pre_at_reset_is_the_reward_of_the_first_state_or_zero_as_the_authors_had_it() -> None:
    # states 1, 2, 3, 4, 5: Reward 1/4, 2/4, 3/4, then -0.1 twice
    assert wrapper_rewards(alpha=1, start=1.0)[0] == pytest.approx([1 / 4, 1 / 4, -0.1 - 3 / 4, 0.0])
    zero = wrapper_rewards(alpha=1, start=1.0, reset_progress="zero")
    assert zero[0] == pytest.approx([2 / 4, 1 / 4, -0.1 - 3 / 4, 0.0])
    assert zero[1] == 4 + 0  # s_0's Reward is never computed (nor the next episode's first state's)


def test_first_step_gives_the_first_step_no_reward_at_alpha_1_as_the_experiments_code_did() -> None:
    # the experiments code's newEnvironment.step: `reward = 0 if len(self.t_rews) == 1 else t_rews[-1] - t_rews[-2]`
    first = wrapper_rewards(alpha=1, start=1.0, reset_progress="first-step")
    assert first[0] == pytest.approx([0.0, 1 / 4, -0.1 - 3 / 4, 0.0])
    assert first[1] == 4 + 0  # as zero: s_0's Reward is never computed
    assert wrapper_rewards(alpha=0, reset_progress="first-step")[0] == wrapper_rewards(alpha=0)[0]
    # reward_every 2 holds Reward between its steps, but the first step is always evaluated: nothing to hold yet
    held = wrapper_rewards(alpha=1, reward_every=2, start=1.0, reset_progress="first-step")[0]
    assert held == pytest.approx([0.0, 1 / 4, 0.0, -0.1 - 3 / 4])


def test_the_experiments_reward_scale_is_position_minus_one_and_minus_5_over_n_without_a_match() -> None:
    reward = CaseBaseReward(CASES, tau=0.01, mu=-0.1, scale="experiments")
    reward.refresh(distance_net())
    observations = np.array([[2.0], [11.0], [5.5]], np.float32)
    assert reward(observations).tolist() == pytest.approx([2 / 4 - 1, 1 / 2 - 1, (-5 - 4) / 4])


def test_a_repeated_state_keeps_its_reward_without_recomputation() -> None:
    rewards, evaluated = wrapper_rewards(alpha=0, freeze_at=2)  # states 0, 1, 2, 2, 2
    assert rewards == pytest.approx([1 / 4, 2 / 4, 2 / 4, 2 / 4])
    assert evaluated == 1 + 2 + 1  # reset state, states 1 and 2, then the next episode's first state
    assert wrapper_rewards(alpha=0)[1] == 1 + 4 + 1


@pytest.mark.parametrize(("cases", "envs"), [(10, 1), (100, 8), (1000, 8)])
def test_batched_reward_equals_algorithm_1(cases: int, envs: int) -> None:
    rng = np.random.default_rng(cases + envs)
    torch.manual_seed(0)
    net = EqualityNet(obs_dim=6, hidden_size=64)
    case_base = [rng.normal(size=(cases // 2, 6)).astype(np.float32) for _ in range(2)]
    observations = rng.normal(size=(envs, 6)).astype(np.float32)
    with torch.no_grad():
        maxima = np.sort(
            [
                float(net(torch.from_numpy(o).expand(cases, 6), torch.from_numpy(np.concatenate(case_base))).max())
                for o in observations
            ]
        )
    # a threshold between two observations' best similarities, so that some match and some get the penalty
    tau = float(maxima[len(maxima) // 2 - 1 : len(maxima) // 2 + 1].mean()) if envs > 1 else float(maxima[0] - 1e-3)
    batched = CaseBaseReward(case_base, tau=tau, mu=-0.1)
    batched.refresh(net)
    expected = [algorithm1_reward(net, o, case_base, tau, -0.1) for o in observations]
    assert expected.count(-0.1) < envs  # at least one match
    np.testing.assert_allclose(batched(observations), expected, atol=1e-6)


def test_in_float64_the_reward_is_the_float64_networks_own_similarity() -> None:
    """equality_precision float64 (the authors' E): the reward's pass agrees with the double-precision network to
    rounding, where the float32 pass of the same weights is some 1e-8 off."""
    rng = np.random.default_rng(0)
    torch.manual_seed(0)
    net = EqualityNet(obs_dim=6, hidden_size=64).to(torch.float64)
    case_base = [rng.normal(size=(20, 6))]
    observations = rng.normal(size=(3, 6))
    with torch.no_grad():
        exact = np.stack(
            [net(torch.from_numpy(o).expand(20, 6), torch.from_numpy(case_base[0])).numpy() for o in observations]
        )
    double = CaseBaseReward(case_base, tau=0.5, mu=-0.1, dtype="float64")
    double.refresh(net)
    single = CaseBaseReward(case_base, tau=0.5, mu=-0.1)
    single.refresh(net)
    np.testing.assert_allclose(double.similarity(observations), exact, rtol=0, atol=1e-14)
    assert np.abs(single.similarity(observations) - exact).max() > 1e-9
    assert double(observations).dtype == np.float32  # rewards as the learners store them


def test_a_float64_equality_net_trains_in_float64() -> None:
    """train_epochs feeds the pairs in the net's precision: a float64 net's pairs are not rounded to float32 first."""
    rng = np.random.default_rng(0)
    agent = rng.normal(size=(4, 30, 2))
    pairs = sample_pairs(rng, agent, [agent[0, ::5]], window_frame=3, expert_window=1, nu=0)
    rounded = tuple(a.astype(np.float32) for a in pairs)
    losses = []
    for given in (pairs, rounded):
        torch.manual_seed(0)
        net = EqualityNet(obs_dim=2, hidden_size=16).to(torch.float64)
        optimizer = torch.optim.Adam(net.parameters(), lr=1e-3, fused=True)
        losses.append(train_epochs(net, optimizer, given, 2, 50, "mse", torch.Generator().manual_seed(0)))
        assert all(p.dtype == torch.float64 for p in net.parameters())
    assert losses[0] != losses[1] and losses[0] == pytest.approx(losses[1], rel=1e-5)


@pytest.mark.parametrize("loss", ["mse", "bce"])
def test_equality_net_learns_temporal_coherence_on_a_chain(loss: str) -> None:
    """Agent trajectories walk a line from random starts; after training, states a few steps apart are similar
    (E > 0.5) and states far apart are not (E < 0.5), with the authors' MSE loss as with cross-entropy."""
    rng = np.random.default_rng(0)
    torch.manual_seed(0)
    starts = rng.uniform(0, 1, size=(40, 1))
    agent = (starts + np.arange(60)[None, :] * 0.05)[..., None].astype(np.float32)  # 40 trajectories x 60 steps
    cases = [agent[0, ::5]]
    net = EqualityNet(obs_dim=1, hidden_size=64)
    optimizer = torch.optim.Adam(net.parameters(), lr=3e-3)
    generator = torch.Generator().manual_seed(0)
    for _ in range(300):
        pairs = sample_pairs(rng, agent, cases, window_frame=5, expert_window=1, nu=0)
        train_epochs(net, optimizer, pairs, 1, 50, loss, generator)
    t = rng.integers(0, 40, 200)
    i = rng.integers(0, 40, 200)
    with torch.no_grad():
        near = net(torch.from_numpy(agent[t, i]), torch.from_numpy(agent[t, i + 2]))
        far = net(torch.from_numpy(agent[t, i]), torch.from_numpy(agent[t, i + 20]))
    assert float(near.mean()) > 0.5 and float(far.mean()) < 0.5
    assert float((near > far).float().mean()) > 0.95


def test_pairs_have_the_authors_counts_and_windows() -> None:
    rng = np.random.default_rng(0)
    agent = np.arange(3 * 50, dtype=np.float32).reshape(3, 50, 1)  # state value = 50 * trajectory + step
    cases = [np.arange(12, dtype=np.float32)[:, None] + 1000]
    s1, s2, target = sample_pairs(rng, agent, cases, window_frame=4, expert_window=2, nu=7)
    assert len(target) == 150 + 150 + 7 + 150 + 150
    agent_pos = (target == 1) & (s1[:, 0] < 1000)
    assert np.all(np.abs(s1[agent_pos] - s2[agent_pos]) <= 3)  # same trajectory, fewer than 4 steps apart
    agent_neg = (target == 0) & (s1[:, 0] < 1000) & (s2[:, 0] < 1000)
    assert np.all(s1[agent_neg, 0] // 50 != s2[agent_neg, 0] // 50)  # two different trajectories
    assert ((s1[:, 0] < 1000) & (s2[:, 0] >= 1000)).sum() == 7  # nu agent-vs-expert negatives
    expert = s1[:, 0] >= 1000
    gaps = np.abs(s1[expert, 0] - s2[expert, 0])
    assert np.all(gaps[target[expert] == 1] < 2) and np.all(gaps[target[expert] == 0] >= 2)
    assert len(sample_pairs(rng, None, cases, 4, 2, 7)[2]) == 300  # before two agent episodes: expert pairs only


@pytest.mark.parametrize("window_fits", [False, True])
def test_positive_pairs_reach_a_trajectorys_final_state_unless_the_window_must_fit(window_fits: bool) -> None:
    """Ours draws positives anywhere, the final state (the goal, the last case) included; the authors' experiments
    code only from starts where a whole window fits: an agent pair then ends by state L - 2, an expert one by case
    N - 2 (ReplayBuffer.get_train_data: o1 = choice(len - frame_size), o2 = o1 + choice(frame_size))."""
    rng = np.random.default_rng(0)
    agent = np.arange(3 * 50, dtype=np.float32).reshape(3, 50, 1)  # state value = 50 * trajectory + step
    cases = [np.arange(12, dtype=np.float32)[:, None] + 1000]
    counts = PairCounts(*[3000] * 4)  # enough draws that the ends are reached where they can be
    s1, s2, target = sample_pairs(rng, agent, cases, 4, 2, 0, counts, window_fits=window_fits)
    positive = target == 1
    agent_steps = np.concatenate([s1[positive & (s1[:, 0] < 1000)], s2[positive & (s2[:, 0] < 1000)]]) % 50
    cases_in = np.concatenate([s1[positive & (s1[:, 0] >= 1000)], s2[positive & (s2[:, 0] >= 1000)]]) - 1000
    assert (agent_steps.max(), cases_in.max()) == ((48, 10) if window_fits else (49, 11))
    assert (agent_steps.min(), cases_in.min()) == (0, 0)
    gaps = np.abs(s1 - s2)[positive]
    assert gaps.max() == 3 and np.all(gaps[s1[positive, 0] >= 1000] < 2)  # the windows themselves unchanged


CHAIN_SUITE = """\
name: chain
seeds: [{seed}]
evaluation: {{every: 2000, episodes: 5}}
tasks:
  - {{domain: BenchChain-v0, horizon: 30, budget: 6000, demonstrations: {{trajectories: 1, subsample: 3}}}}
algorithms:
  cbirl:
    params: {{tau: 0.5, window_frame: 3, pretrain_epochs: 20, hidden_size: 64, equality_lr: 1.0e-3,
             learner: PPO, hyperparameters: {{n_steps: 256, batch_size: 64, learning_rate: 1.0e-3}}}}
"""


def chain_job(tmp_path: Path, datasets: Path, seed: int = 0):  # type: ignore[no-untyped-def]
    path = tmp_path / f"chain{seed}.yaml"
    path.write_text(CHAIN_SUITE.format(seed=seed))
    return load_suite(path, datasets).jobs[0]


def test_equality_precision_float64_trains_the_jobs_equality_net_in_double(
    tmp_path: Path, chain_datasets: Path
) -> None:
    """The switch reaches the job's E: on one seed, its pretraining loss differs from float32's by rounding only."""
    outcomes = {}
    for precision in ("float32", "float64"):
        job = chain_job(tmp_path, chain_datasets)
        spec = {**job.spec, "budget": 512, "params": {**job.spec["params"], "equality_precision": precision}}
        outcomes[precision] = run_job(replace(job, spec=spec), chain_datasets)
        assert outcomes[precision].status == "done", outcomes[precision].error
    first_loss = {
        k: next(d["value"] for d in o.diagnostics if d["name"] == "equality_net/loss") for k, o in outcomes.items()
    }
    assert first_loss["float32"] != first_loss["float64"]
    assert first_loss["float32"] == pytest.approx(first_loss["float64"], rel=1e-4)


def test_positive_pairs_reach_the_jobs_equality_net(tmp_path: Path, chain_datasets: Path) -> None:
    """The switch reaches the job's pair draws: the same seed's E trains on other pairs from its pretraining on."""
    losses = {}
    for mode in ("anywhere", "window-fits"):
        job = chain_job(tmp_path, chain_datasets)
        spec = {**job.spec, "budget": 256, "params": {**job.spec["params"], "positive_pairs": mode}}
        outcome = run_job(replace(job, spec=spec), chain_datasets)
        assert outcome.status == "done", outcome.error
        losses[mode] = [d["value"] for d in outcome.diagnostics if d["name"] == "equality_net/loss"]
    assert len(losses["anywhere"]) == len(losses["window-fits"]) > 2
    assert losses["anywhere"][0] != losses["window-fits"][0]


def test_eval_episode_every_adds_a_deterministic_episode_to_e_after_every_two_agent_episodes(
    tmp_path: Path, chain_datasets: Path
) -> None:
    """With eval_episode_every = 2 horizons, E's buffer holds agent, agent, greedy, ...; 300 steps end before PPO's
    first update (256 of the learner's own steps), so every greedy episode is the initial policy's rollout."""
    job = chain_job(tmp_path, chain_datasets)
    spec = {**job.spec, "budget": 300, "params": {**job.spec["params"], "eval_episode_every": 60}}
    algorithm = train_here(replace(job, spec=spec), chain_datasets)
    env, states = gym.make("BenchChain-v0"), []
    obs, _ = env.reset()
    for _ in range(31):  # the deterministic rollout, frozen at its last state as the task's fixed horizon does
        states.append(obs)
        if obs[0] < 1.0:
            obs = env.step(int(algorithm.predict(obs[None])[0]))[0]
    greedy = np.stack(states)
    buffer = list(algorithm.buffer)
    assert len(buffer) == 10 and algorithm.learner_steps == 300 - 3 * 30  # 7 agent episodes and 3 greedy ones
    assert [i for i, b in enumerate(buffer) if np.array_equal(b, greedy)] == [2, 5, 8]


@pytest.mark.slow
def test_cbirl_learns_to_walk_the_chain_from_three_observed_states(tmp_path: Path, chain_datasets: Path) -> None:
    outcome = run_job(chain_job(tmp_path, chain_datasets), chain_datasets)
    assert outcome.status == "done"
    final = [r["scaled_return"] for r in outcome.rows if r["step"] == 6000]
    assert np.median(final) >= 0.9, final
