"""SB3's actor-critic MLP policy for Discrete actions, with the same arithmetic in fewer calls.

With one observation per step, a PPO step's forward pass is mostly per-call overhead, not arithmetic: nn.Module's
call machinery around every layer and torch.distributions' Categorical (its object, its argument checks). This
policy runs the same arithmetic kernels on the same tensors in the same order, calling each layer's torch function
and the Categorical's formulas directly (its sample as torch.multinomial draws one, without the input checks),
runs the rollout's no-grad calls in inference mode and is called without nn.Module's hook handling, and its Adam
updates all tensors in one `foreach` call, made directly (`LeanAdam`), so actions, values, log-probabilities,
entropies, their gradients and the updated weights are bit-identical to
`ActorCriticPolicy`'s (tests/test_lean_policy.py trains both and compares every weight), and every
row a job stores is the same. Written by hand because SB3 has no lighter path and torch.compile would not keep the
floats (it fuses pointwise operations into its own kernels).
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterator

import gymnasium as gym
import torch
import torch.nn.functional as F
from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn
from torch.optim.adam import _multi_tensor_adam

Call = Callable[[torch.Tensor], torch.Tensor]
_PLANS: weakref.WeakKeyDictionary[nn.Module, tuple[Call, ...]] = weakref.WeakKeyDictionary()


def _plain_call(layer: nn.Module) -> Call:
    """The layer's forward as the one torch call it makes (Linear, Tanh), else its own forward."""
    if type(layer) is nn.Linear:
        weight, bias = layer.weight, layer.bias  # load_state_dict and .to() change these Parameters in place
        return lambda x: F.linear(x, weight, bias)
    if type(layer) is nn.Tanh:
        return torch.tanh
    return layer.forward


def run_layers(module: nn.Module, x: torch.Tensor) -> torch.Tensor:
    """module(x) without nn.Module.__call__'s hook handling (SB3 registers no hooks) and attribute lookups;
    Sequential layer by layer. The plan is kept beside the module, not in it, so that a copied module gets its
    own."""
    plan = _PLANS.get(module)
    if plan is None:
        layers = tuple(module) if isinstance(module, nn.Sequential) else (module,)
        plan = _PLANS[module] = tuple(_plain_call(layer) for layer in layers)
    for call in plan:
        x = call(x)
    return x


def _sample(probs: torch.Tensor) -> torch.Tensor:
    """torch.multinomial(probs, 1, True).view(-1) as torch computes one draw (aten/src/ATen/native/Distributions.cpp,
    multinomial_out): the exponential race argmax(p / q), q ~ Exp(1) from the same generator, without the ten
    tensor operations that check probs first; a softmax's output fails them only when NaN, which the rollout buffer
    (algorithms/common/sb3.py) finds once per rollout. probs (batch x n) -> actions (batch,)."""
    return torch.argmax(probs / torch.empty_like(probs).exponential_(1), dim=-1)


def _log_prob(log_probs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """torch.distributions.Categorical.log_prob without its checks: log_probs (batch x n), actions (batch,). With
    these shapes its broadcast index is the actions themselves."""
    return log_probs.gather(-1, actions.long().unsqueeze(-1)).squeeze(-1)


class LeanAdam(torch.optim.Adam):
    """torch.optim.Adam with foreach=True whose steps call its multi-tensor update directly, without Optimizer.step's
    profiler range, hook handling and per-step state checks (some 75 of 370 us per step on SB3's 256-256 policy):
    the same kernels on the same tensors, so the same weights and moments. The first step, which creates the state,
    and any setting other than SB3's go through Adam.step. `_multi_tensor_adam` is torch's private function (torch
    is pinned); tests/test_lean_policy.py compares the trained weights with SB3's own Adam's."""

    def __init__(self, params, **kwargs) -> None:  # type: ignore[no-untyped-def]
        super().__init__(params, **{**kwargs, "foreach": True})

    @torch.no_grad()
    def step(self, closure: Callable[[], float] | None = None) -> float | None:  # type: ignore[override]
        group = self.param_groups[0]
        params = [p for p in group["params"] if p.grad is not None]
        states = [self.state.get(p) for p in params]
        plain = not (group["amsgrad"] or group["maximize"] or group["capturable"] or group["differentiable"])
        hooked = self._optimizer_step_pre_hooks or self._optimizer_step_post_hooks
        if closure is not None or len(self.param_groups) > 1 or not plain or hooked or not all(states):
            return super().step(closure)
        beta1, beta2 = group["betas"]
        _multi_tensor_adam(
            params,
            [p.grad for p in params],
            [s["exp_avg"] for s in states],  # type: ignore[index]
            [s["exp_avg_sq"] for s in states],  # type: ignore[index]
            [],
            [s["step"] for s in states],  # type: ignore[index]
            None,
            None,
            amsgrad=False,
            has_complex=False,
            beta1=beta1,
            beta2=beta2,
            lr=group["lr"],
            weight_decay=group["weight_decay"],
            eps=group["eps"],
            maximize=False,
            capturable=False,
            differentiable=False,
            decoupled_weight_decay=group["decoupled_weight_decay"],
        )
        return None


class LeanCategoricalPolicy(ActorCriticPolicy):
    """ActorCriticPolicy for a Discrete action space and an MLP over Box observations, as SB3 builds it."""

    def __init__(self, observation_space: gym.spaces.Space, action_space: gym.spaces.Space, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        if not isinstance(action_space, gym.spaces.Discrete) or not isinstance(observation_space, gym.spaces.Box):
            raise TypeError("LeanCategoricalPolicy needs Box observations and a Discrete action space")
        adam = kwargs.get("optimizer_class", torch.optim.Adam) is torch.optim.Adam
        if adam and kwargs.get("optimizer_kwargs") is None:
            # SB3's Adam and eps, with all tensors in one foreach call: on CPU it runs the same per-tensor kernels
            kwargs |= {"optimizer_class": LeanAdam, "optimizer_kwargs": {"eps": 1e-5}}
        super().__init__(observation_space, action_space, *args, **kwargs)
        self._all_parameters = tuple(super().parameters())

    def parameters(self, recurse: bool = True) -> Iterator[nn.Parameter]:
        """nn.Module.parameters, listed once: SB3's gradient clipping asks for them at every minibatch, and walking
        the module tree cost more than the clipping (the modules are all built, and load_state_dict and .to()
        change the Parameters in place)."""
        listed = self.__dict__.get("_all_parameters")
        return iter(listed) if recurse and listed is not None else super().parameters(recurse)

    def _latents(self, obs: torch.Tensor, critic: bool = True) -> tuple[torch.Tensor, torch.Tensor | None]:
        """extract_features and mlp_extractor: (latent_pi, latent_vf), latent_vf None unless `critic`."""
        obs = obs.float()  # preprocess_obs of a Box
        if self.share_features_extractor:
            pi = vf = self.features_extractor.forward(obs)
        else:
            pi = self.pi_features_extractor.forward(obs)
            vf = self.vf_features_extractor.forward(obs) if critic else None
        latent_pi = run_layers(self.mlp_extractor.policy_net, pi)
        return latent_pi, run_layers(self.mlp_extractor.value_net, vf) if critic else None

    def _log_probs(self, latent_pi: torch.Tensor) -> torch.Tensor:
        """Categorical(logits=...).logits: the action net's logits, normalised."""
        logits = run_layers(self.action_net, latent_pi)
        return logits - logits.logsumexp(dim=-1, keepdim=True)

    def __call__(self, obs: torch.Tensor, deterministic: bool = False) -> tuple[torch.Tensor, ...]:
        """forward, without nn.Module.__call__'s hook handling: SB3 registers no hooks on its policy."""
        return self.forward(obs, deterministic)

    def forward(self, obs: torch.Tensor, deterministic: bool = False) -> tuple[torch.Tensor, ...]:
        # SB3's rollout calls it under no_grad; inference mode also skips autograd's version counting (same kernels)
        with torch.inference_mode(not torch.is_grad_enabled()):
            latent_pi, latent_vf = self._latents(obs)
            values = run_layers(self.value_net, latent_vf)
            log_probs = self._log_probs(latent_pi)
            probs = F.softmax(log_probs, dim=-1)
            actions = torch.argmax(probs, dim=1) if deterministic else _sample(probs)  # Categorical's mode or sample
            return actions, values, _log_prob(log_probs, actions)

    def evaluate_actions(self, obs: torch.Tensor, actions: torch.Tensor) -> tuple[torch.Tensor, ...]:
        latent_pi, latent_vf = self._latents(obs)
        log_probs = self._log_probs(latent_pi)
        log_prob = _log_prob(log_probs, actions)
        values = run_layers(self.value_net, latent_vf)
        probs = F.softmax(log_probs, dim=-1)
        entropy = -(torch.clamp(log_probs, min=torch.finfo(log_probs.dtype).min) * probs).sum(-1)  # Categorical's
        return values, log_prob, entropy

    def _predict(self, observation: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        if not deterministic:
            return super()._predict(observation)
        with torch.inference_mode(not torch.is_grad_enabled()):  # SB3's predict calls it under no_grad
            latent_pi, _ = self._latents(observation, critic=False)
            return torch.argmax(F.softmax(self._log_probs(latent_pi), dim=-1), dim=1)  # CategoricalDistribution.mode
