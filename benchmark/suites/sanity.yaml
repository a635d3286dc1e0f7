# Each observation-only method in its own favourable regime, to show that it learns somewhere (issue 42): ten expert
# trajectories at every state (the most the datasets give), twice the paper's budgets, 5 seeds, on the paper's two
# fast domains. A method still at the random policy here is investigated for a bug (docs/findings.md, "Baselines that do not
# learn"). Every learner-based method uses CB-IRL's learner and hyperparameters of the domain, as in the paper suites.
# `pwil` runs on the fixed horizon too (tasks 2 and 3): where the episode ends at the goal its positive reward does
# not pay for finishing (docs/findings.md), so its favourable regime is the one that pays the expert's frozen goal.
# 110 jobs; `bench validate sanity` estimates 5.4 CPU-hours for the 100 its cost tables cover (it scales the paper
# suites' measured costs), but the jobs run so far took 145-700 s each here, some 15 CPU-hours for all 110.
name: sanity
seeds: 5
evaluation: {every: 20000, episodes: 20}
tasks:
  - {domain: mountain-car, budget: 200000, episode_end: termination, demonstrations: {trajectories: 10, subsample: 1}}
  - {domain: acrobot, budget: 120000, episode_end: termination, demonstrations: {trajectories: 10, subsample: 1}}
  - {domain: mountain-car, budget: 200000, demonstrations: {trajectories: 10, subsample: 1}}
  - {domain: acrobot, budget: 120000, demonstrations: {trajectories: 10, subsample: 1}}
algorithms:
  cbirl:
    tasks: &ends-at-the-goal [0, 1]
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
  nearest-progress:
    tasks: *ends-at-the-goal
    per_domain: &learners
      mountain-car: {learner: DQN, hyperparameters: *mountain-car-dqn}
      acrobot: {learner: PPO, hyperparameters: *acrobot-ppo}
  gaifo:
    tasks: *ends-at-the-goal
    per_domain: *learners
  density:
    tasks: *ends-at-the-goal
    per_domain: *learners
  pwil:
    per_domain: *learners
  waifo:
    tasks: *ends-at-the-goal
    per_domain: *learners
  difo:
    tasks: *ends-at-the-goal
    per_domain: *learners
  bco: {tasks: *ends-at-the-goal}
  random: {tasks: *ends-at-the-goal}
  expert: {tasks: *ends-at-the-goal}
