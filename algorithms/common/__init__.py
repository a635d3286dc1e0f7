"""What the methods share: the plugin base for methods built on one SB3 learner (base), the SB3 glue (sb3), the
lean policy, Adam and DQN update (the same arithmetic in fewer calls) and imitation's discriminator trainer glue."""
