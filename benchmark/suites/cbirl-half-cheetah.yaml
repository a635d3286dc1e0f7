# Why does CB-IRL not rise on half-cheetah-discrete in the faithful mode? The paper suite's CB-IRL job as it was
# before it took `reset_progress: first-step` (task 0, `cbirl`, with `zero`) against one change at a time, on the
# same seed:
#   - task 1: a demonstration of the authors' expert's strength (their training mean 1595.6; ours scores 2538.9),
#     recorded by the shipped expert's recipe trained for 174k of its 600k steps (1554.0): PPO's first steps are
#     the shipped expert's own (same seed, constant learning rate). Made by `bench datasets --root R build
#     half-cheetah-discrete --steps 174000` and `bench datasets --root R export half-cheetah-discrete`; its scores
#     are on that expert's scale, about the paper's.
#   - `cbirl-separate`: SB3 2.x's separate policy and value networks of 256-256 instead of the layers shared as the
#     authors' SB3 1.4 built them; `cbirl-first-step-separate` the same with first-step (below), seeds 0-4.
#   - `cbirl-float64`: E, its training and the reward in float64, as the authors' code ran E (ours: float32);
#     seeds 0-2.
#   - `cbirl-first-step`: the first step of an episode earns no reward, as in the experiments code (`reward = 0 if
#     len(self.t_rews) == 1`); the faithful mode's `reset_progress: zero` (the clean code's r_pre = 0) earns about -1
#     there on the experiments' reward scale, some 100 times a step's progress of one case; seeds 0-2; and
#     `cbirl-first-step-matched`, the same on task 1's demonstration of the authors' expert's strength, seeds 0-4.
#     `cbirl-first-step-matched-separate`: both of the changes that helped, the matched demonstration and separate
#     networks (the latter not the authors' setting), seeds 0-4.
#   - `cbirl-first-step-lr2e-4`: first-step with PPO's learning rate 2e-4, the authors' first upload's (their
#     later code: 1e-4); seeds 0-2.
#   - `cbirl-first-step-4envs`: the opt-in faster mode on this domain, for its score: first-step with 4 envs of
#     512-step rollouts, the same 2048-step update batch (not bit-identical; never in the paper suite); seeds 0-4.
#   - `cbirl-first-step-eval`: first-step, and every 10,000 steps one deterministic episode of the policy enters
#     E's buffer and trains E, as the authors' EvalCallback's episode in their training env did; seeds 0-2.
#   - `rl`: the learner's own ceiling, the same PPO on the environment's reward (paper's rl job).
# HalfCheetah-v5 against the authors' v2: `python -m tests.benchmarks.cheetah_versions` (v4, v2's model on the
# mujoco bindings, steps bit for bit like v5; v2 needs mujoco-py, which cannot be installed here).
name: cbirl-half-cheetah
like: paper
seeds: [0]
tasks:
  - {domain: half-cheetah-discrete, budget: 1000000, episode_end: termination,
     demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: half-cheetah-discrete, budget: 1000000, episode_end: termination,
     demonstrations: {trajectories: 1, subsample: 10, keep: authors},
     dataset: ../../datasets/matched/half-cheetah-discrete-174k}
algorithms:
  cbirl:
    params: &cbirl {mu: -0.1, hidden_size: 256, reward_scale: experiments, reset_progress: zero, tau: 0.05, alpha: 1,
                    window_frame: 30, nu: 20, buffer_trajectories: 100, equality_lr: 1.0e-4, learner: PPO}
    per_domain: &shared
      half-cheetah-discrete: {shared_layers: [256, 256], hyperparameters: {learning_rate: 1.0e-4, ent_coef: 0.0}}
  cbirl-float64:  # seeds 1 and 2 beside the paper suite's float32 seeds 1 and 2 (reports/paper)
    algorithm: cbirl
    tasks: [0]
    seeds: [0, 1, 2]
    params: {<<: *cbirl, equality_precision: float64}
    per_domain: *shared
  cbirl-first-step:
    algorithm: cbirl
    tasks: [0]
    seeds: [0, 1, 2]
    params: {<<: *cbirl, reset_progress: first-step}
    per_domain: *shared
  cbirl-first-step-matched:
    algorithm: cbirl
    tasks: [1]
    seeds: [0, 1, 2, 3, 4]
    params: {<<: *cbirl, reset_progress: first-step}
    per_domain: *shared
  cbirl-first-step-eval:
    algorithm: cbirl
    tasks: [0]
    seeds: [0, 1, 2]
    params: {<<: *cbirl, reset_progress: first-step, eval_episode_every: 10000}
    per_domain: *shared
  cbirl-separate:
    algorithm: cbirl
    tasks: [0]
    params: *cbirl
    per_domain: &separate
      half-cheetah-discrete:
        hyperparameters: {learning_rate: 1.0e-4, ent_coef: 0.0, policy_kwargs: {net_arch: [256, 256]}}
  cbirl-first-step-separate:
    algorithm: cbirl
    tasks: [0]
    seeds: [0, 1, 2, 3, 4]
    params: {<<: *cbirl, reset_progress: first-step}
    per_domain: *separate
  cbirl-first-step-matched-separate:
    algorithm: cbirl
    tasks: [1]
    seeds: [0, 1, 2, 3, 4]
    params: {<<: *cbirl, reset_progress: first-step}
    per_domain: *separate
  cbirl-first-step-lr2e-4:
    algorithm: cbirl
    tasks: [0]
    seeds: [0, 1, 2]
    params: {<<: *cbirl, reset_progress: first-step}
    per_domain:
      half-cheetah-discrete: {shared_layers: [256, 256], hyperparameters: {learning_rate: 2.0e-4, ent_coef: 0.0}}
  cbirl-first-step-4envs:
    algorithm: cbirl
    tasks: [0]
    seeds: [0, 1, 2, 3, 4]
    params: {<<: *cbirl, reset_progress: first-step, n_envs: 4}
    per_domain:
      half-cheetah-discrete:
        shared_layers: [256, 256]
        hyperparameters: {learning_rate: 1.0e-4, ent_coef: 0.0, n_steps: 512}
  rl:
    tasks: [0]
    per_domain:
      half-cheetah-discrete: {learner: PPO, shared_layers: [256, 256], hyperparameters: {learning_rate: 1.0e-4, ent_coef: 0.0}}
