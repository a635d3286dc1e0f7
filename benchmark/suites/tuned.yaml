# The tuned comparison (issue 42): the observation-only methods of cbirl-paper-fast on its tasks, demonstrations and
# learners, each with the best configuration of its `bench tune` study on the domain (reports/tuned/results/_tune:
# 10 trials of up to 2 tuning seeds each at the task's budget, the same for every method), evaluated on the suite's
# 5 seeds, which no trial ran. `bench compare reports/cbirl-paper-fast reports/tuned --tuned` sets each method's
# tuned configuration against its defaults, run by run. Methods and mountain-car's task join as their studies finish.
name: tuned
like: cbirl-paper-fast
tasks:  # cbirl-paper-fast's acrobot task, as it is there
  - {domain: acrobot, budget: 60000, episode_end: termination,
     expert: authors, demonstrations: {trajectories: 1, subsample: 10, keep: authors}}
algorithms:
  cbirl:
    tuned: ../../reports/tuned/results/_tune
    # cbirl-paper-fast's CB-IRL settings, but E's positive pairs drawn anywhere, as the studies drew them (they ran
    # before cbirl-paper-fast took the authors' window-fits)
    params: {mu: -0.1, hidden_size: 256, buffer_trajectories: 100, reward_scale: experiments, reset_progress: zero,
             positive_pairs: anywhere}
    per_domain:  # the learner is cbirl-paper-fast's `rl` entry's, as there
      acrobot: {tau: 0.5, alpha: 0, window_frame: 10, nu: 5, equality_lr: 5.0e-4}
  nearest-progress:
    tuned: ../../reports/tuned/results/_tune
    params: {reward_scale: experiments, reset_progress: zero}
  density: {tuned: ../../reports/tuned/results/_tune}
  pwil: {tuned: ../../reports/tuned/results/_tune}
  gaifo: {tuned: ../../reports/tuned/results/_tune}
  waifo: {tuned: ../../reports/tuned/results/_tune}
  difo: {tuned: ../../reports/tuned/results/_tune}
  bco: {tuned: ../../reports/tuned/results/_tune}  # every 10th state, as cbirl-paper-fast's `bco`
  random: {}  # the levels the scores are read against
  expert: {}
