"""CB-IRL (Case-Based Inverse Reinforcement Learning using temporal coherence): the `cbirl` algorithm."""

from algorithms.cbirl.algorithm import CBIRL, CBIRLParams
from algorithms.cbirl.equality_net import EqualityNet
from algorithms.cbirl.reward import CaseBaseReward

__all__ = ["CBIRL", "CBIRLParams", "CaseBaseReward", "EqualityNet"]
