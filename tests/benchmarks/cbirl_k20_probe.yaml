# Why CB-IRL fails on mountain-car at k = 20 in the robustness study but not at 10 or 50: robustness's CB-IRL jobs
# of those rates (same specs, so the same job ids), the k = 20 task with truncated episodes instead, and the
# authors' negative reward scale on both k = 20 tasks; 2 seeds. Run with --keep-checkpoints and read a job's
# checkpoint with `python -m tests.benchmarks.cbirl_probe RESULTS JOB_ID` (README, "How the methods degrade").
name: cbirl-k20-probe
seeds: 2
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000, episode_end: termination, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: mountain-car, budget: 100000, episode_end: termination, demonstrations: {trajectories: 1, subsample: 20}}
  - {domain: mountain-car, budget: 100000, episode_end: termination, demonstrations: {trajectories: 1, subsample: 50}}
  - {domain: mountain-car, budget: 100000, episode_end: truncation, demonstrations: {trajectories: 1, subsample: 20}}
algorithms:
  cbirl:
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100}
    per_domain: &mountain-car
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
  cbirl-experiments-scale:
    algorithm: cbirl
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100, reward_scale: experiments}
    per_domain: *mountain-car
    tasks: [1, 3]
