# The paper, reproduced: its four domains at its budgets in the faithful mode (the settings of the authors'
# experiments code; docs/paper.md, "Deviations"), on demonstrations of the authors' own trained experts, one expert
# trajectory, every 10th state, 20 evaluation episodes every 10,000 steps, 5 seeds of every algorithm (seed s
# imitates trajectory s, whatever the algorithm), every algorithm evaluated by its deterministic policy. Every
# learner-based baseline uses CB-IRL's learner and hyperparameters of the domain (shared policy/value layers of
# 256-256 on lunar-lander and half-cheetah, as the authors' SB3 1.4 built net_arch [256, 256]); gaifo-paper uses
# tf2rl's DQN and schedule, as the paper's GAIfO did. Hours of CPU per long-domain job: run it on a cluster
# (--executor ray) or leave it running; reruns resume (reports/paper/ holds the finished jobs).
name: paper
seeds: 5
evaluation: {every: 10000, episodes: 20}
execution: {timeout: 14400}
tasks:
  - {domain: mountain-car, budget: 100000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: acrobot, budget: 60000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: lunar-lander, budget: 1000000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: half-cheetah-discrete, budget: 1000000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
algorithms:
  cbirl:
    # reset_progress: zero is the authors' clean code's; their experiments code's is first-step (docs/paper.md,
    # Deviations). They differ only where alpha is 1: lunar-lander and half-cheetah-discrete use first-step, the
    # fast domains keep zero (the same rewards at alpha 0, and their jobs' ids)
    params: {mu: -0.1, hidden_size: 256, reward_scale: experiments, reset_progress: zero,
             positive_pairs: window-fits}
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
        shared_layers: [256, 256]
        reset_progress: first-step
        hyperparameters: &lunar-lander-ppo {learning_rate: 1.0e-4}
      half-cheetah-discrete:  # the experiments code: nu 20 (the clean config: 100), no entropy bonus (clean: 0.001)
        tau: 0.05
        alpha: 1
        window_frame: 30
        nu: 20
        buffer_trajectories: 100
        equality_lr: 1.0e-4
        learner: PPO
        shared_layers: [256, 256]
        reset_progress: first-step
        hyperparameters: &half-cheetah-ppo {learning_rate: 1.0e-4, ent_coef: 0.0}
  nearest-progress:  # CB-IRL's reward by the nearest kept state (standardised distance), no E: does E matter?
    params: {reward_scale: experiments, reset_progress: zero}
    per_domain:
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
      lunar-lander: {alpha: 1, reset_progress: first-step, learner: PPO, shared_layers: [256, 256],
                     hyperparameters: *lunar-lander-ppo}
      half-cheetah-discrete: {alpha: 1, reset_progress: first-step, learner: PPO, shared_layers: [256, 256],
                              hyperparameters: *half-cheetah-ppo}
  gaifo-paper:  # every expert state as 1-step pairs; half-cheetah: 10-step expert pairs against 1-step agent pairs
    demonstrations: {subsample: 1}
    params: {disc_schedule: interleaved, disc_init: glorot}  # tf2rl's IRLTrainer and Keras' Dense
    per_domain:
      acrobot: {disc_lr: 1.0e-7, hyperparameters: {learning_rate: 1.0e-4}}
      half-cheetah-discrete: {agent_stride: one, demonstrations: {subsample: 10}}
  bco: {}  # every 10th state, like CB-IRL: a 10-step inverse model
  rl:  # the same learners on the environment's own reward
    per_domain: &learners
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
      lunar-lander: {learner: PPO, shared_layers: [256, 256], hyperparameters: *lunar-lander-ppo}
      half-cheetah-discrete: {learner: PPO, shared_layers: [256, 256], hyperparameters: *half-cheetah-ppo}
  gaifo:  # ours on CB-IRL's kept states and CB-IRL's learner
    per_domain: *learners
  bco-k1:  # every expert state: the original BCO
    algorithm: bco
    demonstrations: {subsample: 1}
  gail:  # privileged: the expert's actions in CB-IRL's kept states
    per_domain: *learners
  bc: {}  # privileged: the expert's actions in CB-IRL's kept states
  random: {}
  expert: {}
