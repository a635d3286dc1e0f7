"""`gail`: generative adversarial imitation learning with the expert's actions (Ho & Ermon 2016), imitation's GAIL.

A privileged reference: its discriminator D(s, a) reads the expert's actions, which observation-only algorithms
never see. With subsample k it gets the (state, action) pairs of the kept states 0, k, 2k, ... only.
"""

from __future__ import annotations

from algorithms.bc import transitions
from algorithms.common.sb3 import make_learner, make_vec_env
from algorithms.gaifo import AdversarialImitation, GAIfOParams, make_gail, with_relabelling
from benchmark.plugin.protocol import Capability, TrainingContext
from benchmark.plugin.registry import register


@register("gail")
class GAIL(AdversarialImitation):
    """GAIL on the expert's state-action pairs (privileged: uses expert actions)."""

    Params = GAIfOParams
    capabilities = frozenset({Capability.EXPERT_ACTIONS})

    def __init__(self, context: TrainingContext) -> None:
        from imitation.rewards.reward_nets import BasicRewardNet

        super().__init__(context)
        p = self.params
        expert = transitions(*context.demonstrations.state_action_pairs())  # D(s, a) reads no next state
        venv = make_vec_env(context.make_env, p.n_envs)
        learner = make_learner(
            p.model_copy(update={"hyperparameters": with_relabelling(p, p.hyperparameters)}), venv, context.seed
        )
        reward_net = BasicRewardNet(
            venv.observation_space, venv.action_space, use_state=True, use_action=True, use_next_state=False,
            use_done=False, hid_sizes=tuple(p.disc_hidden),
        )  # fmt: skip
        self.trainer, self._log_dir = make_gail(expert, venv, learner, reward_net, p)
        self.trainer_expert = expert
