# What each setting of the authors' experiments code does to CB-IRL, alone and all together (the faithful mode),
# against ours, on the paper's two fast domains at its budgets with 5 seeds. Task-level settings (how a training
# episode ends, which demonstration states are kept) are tasks of their own; CB-IRL's own ones are variants.
# Shared policy/value layers matter only where the authors' net_arch was [256, 256] (lunar-lander, half-cheetah).
name: cbirl-fidelity
seeds: 5
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: mountain-car, budget: 100000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: mountain-car, budget: 100000,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: mountain-car, budget: 100000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: acrobot, budget: 60000,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: acrobot, budget: 60000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: acrobot, budget: 60000,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: acrobot, budget: 60000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
algorithms:
  cbirl:  # ours, on every task: alone under each task-level setting, and under both (tasks 3 and 7)
    params: &ours {mu: -0.1, hidden_size: 256, buffer_trajectories: 100}
    per_domain: &authors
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
      acrobot:
        tau: 0.5
        alpha: 0
        window_frame: 10
        nu: 5
        equality_lr: 5.0e-4
        learner: PPO
        hyperparameters: {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}
  cbirl-experiments-scale:  # alone, on ours tasks
    algorithm: cbirl
    params: {<<: *ours, reward_scale: experiments}
    per_domain: *authors
    tasks: [0, 4]
  cbirl-zero-reset:
    algorithm: cbirl
    params: {<<: *ours, reset_progress: zero}
    per_domain: *authors
    tasks: [0, 4]
  cbirl-window-fits:  # alone, on ours tasks: E's positive pairs only where a whole window fits, never the final state
    algorithm: cbirl
    params: {<<: *ours, positive_pairs: window-fits}
    per_domain: *authors
    tasks: [0, 4]
  cbirl-faithful:  # every setting of the experiments code: both reward settings and the pairs on the faithful tasks
    algorithm: cbirl
    params: {<<: *ours, reward_scale: experiments, reset_progress: zero, positive_pairs: window-fits}
    per_domain: *authors
    tasks: [3, 7]
  cbirl-faithful-float64:  # the faithful mode with E, its training and the reward in float64, as the authors ran E
    algorithm: cbirl
    params: {<<: *ours, reward_scale: experiments, reset_progress: zero, positive_pairs: window-fits,
             equality_precision: float64}
    per_domain: *authors
    tasks: [3, 7]
