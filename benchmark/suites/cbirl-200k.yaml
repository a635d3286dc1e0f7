# CB-IRL on the two long paper domains, one seed at a 200k-step budget with the authors' values: shows that it runs
# and that the scaled return rises (the paper trained 1M steps; see paper.yaml).
name: cbirl-200k
seeds: 1
evaluation: {every: 20000, episodes: 20}
tasks:
  - {domain: lunar-lander, budget: 200000, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: half-cheetah-discrete, budget: 200000, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  cbirl:
    params: {mu: -0.1, hidden_size: 256}
    per_domain:
      lunar-lander:
        tau: 0.01
        alpha: 1
        window_frame: 20
        nu: 0
        buffer_trajectories: 200
        equality_lr: 1.0e-4
        learner: PPO
        hyperparameters: {learning_rate: 1.0e-4, policy_kwargs: {net_arch: [256, 256]}}
      half-cheetah-discrete:
        tau: 0.05
        alpha: 1
        window_frame: 30
        nu: 100
        buffer_trajectories: 100
        equality_lr: 1.0e-4
        learner: PPO
        hyperparameters: {learning_rate: 1.0e-4, ent_coef: 0.001, policy_kwargs: {net_arch: [256, 256]}}
