"""Where does a CB-IRL run stall: in its reward, or in its policy? Read a finished job's kept checkpoint (`bench run
... --keep-checkpoints`) and report which case-base state its Equality Net matches along the dataset's expert
trajectories the run never saw, and along the agent's own last training episodes (its replay buffer), with each
episode's mean reward per step and its discounted return up to its end (the learner's gamma); and how similar E finds
consecutive cases.

    python -m tests.benchmarks.cbirl_probe results/cbirl-half-cheetah b3eff040884c6f6a

If the matched position rises with time along unseen expert trajectories, E measures progress as the paper means it
and the reward can guide a policy; if the agent's episodes then stop at an early case, the policy has not learned to
follow it (e.g. a local optimum near the start), which no change to E or to the demonstration would fix. If the
agent's episodes earn a larger return than the expert's while going less far, the reward itself has a local optimum.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from algorithms.cbirl.equality_net import EqualityNet
from algorithms.cbirl.reward import CaseBaseReward
from benchmark.data import datasets
from benchmark.execution import checkpoints

TIMES = 11  # the matched case is printed at this many evenly spaced steps of each episode


def matched_cases(reward: CaseBaseReward, states: np.ndarray) -> np.ndarray:
    """The case index E matches for each of `states` (steps x obs_dim), -1 where no case exceeds tau: (steps,)."""
    similarity = reward.similarity(states.astype(np.float32))
    return np.where(similarity.max(axis=1) > reward.tau, similarity.argmax(axis=1), -1)


def main(results: Path, job_id: str) -> None:
    spec = json.loads(pd.read_parquet(results / "_jobs" / f"{job_id}.parquet")["spec"].iloc[0])
    if spec.get("plugin", spec["algorithm"]) != "cbirl":  # a variant's label is its own; the registered name is cbirl
        raise SystemExit(f"{job_id} is a {spec['algorithm']} job; the probe reads CB-IRL's Equality Net")
    state = checkpoints.load(results / "_checkpoints" / f"{job_id}.pt", job_id)  # torch.load(weights_only=True)
    if state is None:
        raise SystemExit(f"{results}/_checkpoints: no readable checkpoint of {job_id} (run with --keep-checkpoints)")
    dataset = datasets.load(spec["domain"], None, spec.get("dataset"))
    demos, params = spec["demonstrations"], spec["params"]
    cases = list(dataset.view(demos["indices"], demos["subsample"], False, demos.get("keep", "every-kth")).observations)
    net = EqualityNet(cases[0].shape[1], params.get("hidden_size", 256))
    net.load_state_dict(state["algorithm"]["net"])
    reward = CaseBaseReward(cases, params.get("tau", 0.01), params.get("mu", -0.1), params.get("reward_scale", "clean"))
    reward.refresh(net)
    print(
        f"{job_id}: {spec['domain']}, seed {spec['seed']}, checkpoint at {state['steps']} steps; case base of "
        f"{sum(len(c) for c in cases)} states; matched case at {TIMES} evenly spaced steps of each episode"
    )
    between = reward.similarity(cases[0])  # the first trajectory's cases (its columns come first) against all
    print(
        "  E(case j, case j + 1) of the first trajectory: "
        + " ".join(f"{between[j, j + 1]:.2f}" for j in range(len(cases[0]) - 1))
    )
    gamma = params.get("hyperparameters", {}).get("gamma", 0.99)
    observations = dataset.array("observations")
    unseen = [i for i in range(dataset.trajectories) if i not in demos["indices"]][:4]
    for name, states in [
        *((f"expert trajectory {i}", observations[i]) for i in unseen),
        *((f"agent episode {k}", state["algorithm"]["buffer"][k].numpy()) for k in (-3, -2, -1)),
    ]:
        cases_at = matched_cases(reward, states)
        steps = np.linspace(0, len(states) - 1, TIMES).round().astype(int)
        rewards = reward(states[1:].astype(np.float32))  # r(s_1) .. r(s_H)
        to_end = rewards[: datasets.episode_end(states)]  # r(s_1) .. r(s_end)
        print(
            f"  {name:20s} first coordinate in [{states[:, 0].min():.3g}, {states[:, 0].max():.3g}], last at the end "
            f"{states[-1, -1]:.3g}; reward per step "
            f"{rewards.mean():4.2f}, return to the end {to_end @ gamma ** np.arange(len(to_end)):5.1f}; matched: "
            + " ".join(f"{c:3d}" for c in cases_at[steps])
        )
    furthest = [int(matched_cases(reward, t.numpy()).max()) for t in state["algorithm"]["buffer"]]
    print(
        f"  the buffer's {len(furthest)} agent episodes: furthest case matched, min/quartiles/max "
        f"{np.percentile(furthest, [0, 25, 50, 75, 100]).astype(int).tolist()} of {len(cases[0])}"
    )


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2])
