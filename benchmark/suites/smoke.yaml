# The smoke suite: every built-in algorithm on two paper domains with small budgets, in a few minutes on 2 cores.
# Its numbers show the pipeline works, not how good an algorithm is.
name: smoke
seeds: 2
evaluation: {every: 5000, episodes: 10}
tasks:
  - {domain: mountain-car, budget: 10000, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: acrobot, budget: 10000, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  cbirl:  # the authors' acrobot values on both domains, with PPO
    params:
      tau: 0.5
      window_frame: 10
      nu: 5
      equality_lr: 5.0e-4
      learner: PPO
      hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}
  nearest-progress:  # CB-IRL without its Equality Net: the nearest kept state's position
    params: {learner: PPO, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  gaifo:  # every expert state, as the paper gave GAIfO
    demonstrations: {subsample: 1}
    params: {learner: PPO, n_envs: 4, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  gaifo-paper:  # tf2rl's DQN with a small replay buffer and warm-up, so that it learns within the budget
    demonstrations: {subsample: 1}
    params:
      disc_updates: 250  # one per policy update, as tf2rl's: 1000 steps a round, an update every 4th
      hyperparameters: {learning_starts: 2000, buffer_size: 20000, train_freq: 4, target_update_interval: 1000,
                        exploration_initial_eps: 0.1, exploration_final_eps: 0.1, policy_kwargs: {net_arch: [64, 64]}}
  bco: {}
  density:
    params: {learner: PPO, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  pwil:
    params: {learner: PPO, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  waifo:
    params: {learner: PPO, n_envs: 4, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  difo:
    params: {learner: PPO, n_envs: 4, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  gail:
    demonstrations: {subsample: 1}
    params: {learner: PPO, n_envs: 4, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  bc: {}
  random: {}
  expert: {}
  rl:
    params: {learner: PPO, hyperparameters: {n_steps: 256, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
