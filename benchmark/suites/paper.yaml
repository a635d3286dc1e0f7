# The paper's protocol on all four domains with the authors' per-domain hyperparameters (ORIGINAL-CODE-FACTS 1.2,
# 1.3): one expert trajectory, every 10th state, 3 seeds, 20 evaluation episodes every 10,000 steps. Hours of CPU
# per lunar-lander and half-cheetah job: run it on a cluster (--executor ray) or leave it running; reruns resume.
# Every learner-based baseline uses CB-IRL's learner and hyperparameters of the domain.
# Note: in SB3 >= 1.8, net_arch [256, 256] gives the policy and the value function separate networks; the authors'
# SB3 1.4 shared them.
name: paper
seeds: 3
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: acrobot, budget: 60000, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: lunar-lander, budget: 1000000, demonstrations: {trajectories: 1, subsample: 10}}
  - {domain: half-cheetah-discrete, budget: 1000000, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  cbirl:
    params: {mu: -0.1, hidden_size: 256}
    per_domain:
      mountain-car:
        tau: 0.01
        alpha: 0
        window_frame: 20
        nu: 0
        buffer_trajectories: 100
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
        buffer_trajectories: 100
        equality_lr: 5.0e-4
        learner: PPO
        hyperparameters: &acrobot-ppo {n_steps: 256, gamma: 0.99, gae_lambda: 0.94, n_epochs: 4, ent_coef: 0.0}
      lunar-lander:
        tau: 0.01
        alpha: 1
        window_frame: 20
        nu: 0
        buffer_trajectories: 200
        equality_lr: 1.0e-4
        learner: PPO
        hyperparameters: &lunar-lander-ppo {learning_rate: 1.0e-4, policy_kwargs: {net_arch: [256, 256]}}
      half-cheetah-discrete:
        tau: 0.05
        alpha: 1
        window_frame: 30
        nu: 100
        buffer_trajectories: 100
        equality_lr: 1.0e-4
        learner: PPO
        hyperparameters: &half-cheetah-ppo
          learning_rate: 1.0e-4
          ent_coef: 0.001
          policy_kwargs: {net_arch: [256, 256]}
  gaifo:  # every expert state, as the paper gave GAIfO; CB-IRL's learner of each domain
    demonstrations: {subsample: 1}
    per_domain: &learners
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
      lunar-lander: {learner: PPO, hyperparameters: *lunar-lander-ppo}
      half-cheetah-discrete: {learner: PPO, hyperparameters: *half-cheetah-ppo}
  bco: {}  # every 10th state, like CB-IRL: a 10-step inverse model
  bco-k1:  # every expert state: the original BCO
    algorithm: bco
    demonstrations: {subsample: 1}
  bc: {}  # privileged: the expert's actions in CB-IRL's kept states
  gail:  # privileged: the expert's actions in CB-IRL's kept states
    per_domain: *learners
  rl:  # the same learners on the environment's own reward
    per_domain: *learners
  random: {}
  expert: {}
