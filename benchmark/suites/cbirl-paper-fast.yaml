# The paper's two fast domains in the faithful mode: the settings of the authors' experiments code (docs/paper.md,
# "Deviations"), on demonstrations of the authors' own trained experts, one expert trajectory, every 10th state, 5
# seeds, 20 evaluation episodes every 10,000 steps, every algorithm evaluated by its deterministic policy. The
# paper's CB-IRL reached a final median scaled return of 0.948 (mountain-car) and 0.975 (acrobot) on its scale, its
# GAIfO (here gaifo-paper) 0.392 and 0.667. Every learner-based baseline uses CB-IRL's learner and hyperparameters
# of the domain, so that the rewards differ and nothing else; gaifo-paper uses tf2rl's DQN and schedule, as the
# paper did.
name: cbirl-paper-fast
seeds: 5
evaluation: {every: 10000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 100000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
  - {domain: acrobot, budget: 60000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
algorithms:
  cbirl:
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100, reward_scale: experiments, reset_progress: zero,
             positive_pairs: window-fits}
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
  nearest-progress:  # CB-IRL's reward by the nearest kept state (standardised distance), no E: does E matter?
    params: {reward_scale: experiments, reset_progress: zero}
    per_domain:
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
  gaifo-paper:  # every expert state as 1-step pairs, tf2rl's settings (acrobot: D lr 1e-7, DQN lr 1e-4)
    demonstrations: {subsample: 1}
    params: {disc_schedule: interleaved, disc_init: glorot}  # tf2rl's IRLTrainer and Keras' Dense
    per_domain:
      acrobot: {disc_lr: 1.0e-7, hyperparameters: {learning_rate: 1.0e-4}}
  gaifo:  # ours on CB-IRL's ten kept states and CB-IRL's learner
    per_domain: &learners
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
  gaifo-all:  # ours on every expert state, as the paper gave GAIfO
    algorithm: gaifo
    demonstrations: {subsample: 1}
    per_domain: *learners
  density:  # the field's other observation-only methods, on CB-IRL's learners and the same states
    per_domain: *learners
  pwil:
    per_domain: *learners
  waifo:
    per_domain: *learners
  difo:
    per_domain: *learners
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
