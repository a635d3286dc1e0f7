# PPO's stability on the fixed-horizon acrobot: with the authors' single env and 256-step rollouts both rl and cbirl
# collapse to -500 now and then (see docs/findings.md); 4 envs, i.e. 1024 steps per update, keep them stable.
name: cbirl-acrobot-stability
seeds: 3
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: acrobot, budget: 60000, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  cbirl-4envs:
    algorithm: cbirl
    params: {tau: 0.5, alpha: 0, window_frame: 10, nu: 5, equality_lr: 5.0e-4, learner: PPO, n_envs: 4,
             hyperparameters: {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
  cbirl-ent:
    algorithm: cbirl
    params: {tau: 0.5, alpha: 0, window_frame: 10, nu: 5, equality_lr: 5.0e-4, learner: PPO,
             hyperparameters: {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.01}}
  rl-4envs:
    algorithm: rl
    params: {learner: PPO, n_envs: 4, hyperparameters: {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}}
