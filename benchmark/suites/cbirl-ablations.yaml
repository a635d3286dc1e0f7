# CB-IRL ablations on the cbirl-paper-fast tasks, against cbirl with the authors' values in the same run: binary
# cross-entropy instead of the authors' MSE for the Equality Net, and the reward recomputed only every 5th step
# (the paper's Section 6 speed-up).
name: cbirl-ablations
seeds: 3
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: acrobot, budget: 60000, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  cbirl-bce:
    algorithm: cbirl
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100, loss: bce}
    per_domain:
      mountain-car:
        tau: 0.01
        alpha: 0
        window_frame: 20
        nu: 0
        equality_lr: 3.0e-3
        learner: DQN
        hyperparameters: &mountain-car-dqn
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
        hyperparameters: &acrobot-ppo {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}
  cbirl:
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100}
    per_domain: &authors
      mountain-car: {tau: 0.01, alpha: 0, window_frame: 20, nu: 0, equality_lr: 3.0e-3, learner: DQN,
                     hyperparameters: *mountain-car-dqn}
      acrobot: {tau: 0.5, alpha: 0, window_frame: 10, nu: 5, equality_lr: 5.0e-4, learner: PPO,
                hyperparameters: *acrobot-ppo}
  cbirl-every5:
    algorithm: cbirl
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100, reward_every: 5}
    per_domain: *authors
