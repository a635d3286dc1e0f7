# CB-IRL's opt-in faster modes, for their score (their speed: tests/benchmarks/test_throughput.py), on the tasks and
# seeds of cbirl-paper-fast as it first ran, on our experts' demonstrations: `cbirl` as there, `cbirl-bf16` with
# the reward's large matrix product in bfloat16, and on acrobot (PPO) `cbirl-4envs`, 4 envs of 64-step rollouts:
# the same 256-step update batch. Neither mode is bit-identical to `cbirl`, and neither runs in the paper suites.
name: cbirl-fast-modes
seeds: 5
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000, episode_end: termination,
     demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: acrobot, budget: 60000, episode_end: termination,
     demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
algorithms:
  cbirl:
    params: &cbirl {mu: -0.1, hidden_size: 256, buffer_trajectories: 100, reward_scale: experiments, reset_progress: zero}
    per_domain: &domains
      mountain-car:
        tau: 0.01
        alpha: 0
        window_frame: 20
        nu: 0
        equality_lr: 3.0e-3
        learner: DQN
        hyperparameters:
          learning_rate: 1.0e-3
          batch_size: 256
          buffer_size: 30000
          learning_starts: 10000
          gamma: 0.99
          target_update_interval: 600
          train_freq: 16
          gradient_steps: 8
          exploration_fraction: 0.2
          exploration_final_eps: 0.1
          policy_kwargs: {net_arch: [128, 128]}
      acrobot: &acrobot
        tau: 0.5
        alpha: 0
        window_frame: 10
        nu: 5
        equality_lr: 5.0e-4
        learner: PPO
        hyperparameters: {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}
  cbirl-bf16:
    algorithm: cbirl
    params: {<<: *cbirl, reward_precision: bfloat16}
    per_domain: *domains
  cbirl-4envs:
    algorithm: cbirl
    tasks: [1]
    params: {<<: *cbirl, n_envs: 4}
    per_domain:
      acrobot: {<<: *acrobot, hyperparameters: {n_steps: 64, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
