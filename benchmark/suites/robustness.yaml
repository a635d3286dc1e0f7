# How each method degrades as the demonstration gets sparser and shorter: mountain-car and acrobot at the paper's
# budgets, one expert trajectory at every 1st, 2nd, 5th, 10th, 20th and 50th state, and 5 trajectories at every
# 10th (1 is in the first grid); 5 seeds. Training episodes end as the authors' did (termination), which keeps PPO
# stable on the fixed-horizon acrobot; demonstrations keep every k-th state and the final one (ours). CB-IRL has the
# authors' hyperparameters of each domain; every learner-based method uses CB-IRL's learner; gaifo sees the same
# states as the others, and so do the field's other observation-only methods (density, pwil, waifo, difo). 700
# jobs (`bench validate robustness` estimates their CPU time): bench run robustness --yes, or --algorithm for part.
name: robustness
seeds: 5
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000, episode_end: termination,
     demonstrations: {trajectories: 1, subsample: [1, 2, 5, 10, 20, 50]}}
  - {domain: mountain-car, budget: 100000, episode_end: termination, demonstrations: {trajectories: 5, subsample: 10}}
  - {domain: acrobot, budget: 60000, episode_end: termination,
     demonstrations: {trajectories: 1, subsample: [1, 2, 5, 10, 20, 50]}}
  - {domain: acrobot, budget: 60000, episode_end: termination, demonstrations: {trajectories: 5, subsample: 10}}
algorithms:
  cbirl:
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100}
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
  gaifo:
    per_domain: &learners
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
  density:  # the field's other observation-only methods, on CB-IRL's learners and the same states
    per_domain: *learners
  pwil:
    per_domain: *learners
  waifo:
    per_domain: *learners
  difo:
    per_domain: *learners
  nearest-progress:  # CB-IRL's reward by the nearest kept state (standardised distance), no E: does E matter?
    per_domain: *learners
  bco: {}
  bc: {}
  random: {}
  expert: {}
