"""A leaner TD3 update for Stable-Baselines3: the twin critics as one batched module, and the update written out.

:class:`FastTD3` *is* SB3's ``TD3`` (same collection loop, callbacks, logger, save / load, replay
buffers) with changes that cut the cost of an update on a CPU without changing the algorithm:

* :class:`BatchedTwinCritic` holds the ``n_critics`` Q-networks as stacked weight tensors and
  evaluates all of them with one ``baddbmm`` per layer instead of one ``Linear`` per critic per
  layer. Each critic is initialised exactly like ``nn.Linear`` (uniform in +-1/sqrt(fan_in)).
* The update (:class:`_ManualUpdate`, the default ``update_impl="auto"``) computes SB3's TD3 losses
  (clipped double-Q target with target-policy smoothing; the sum of the critics' MSE; the delayed
  actor loss on Q1 with the critic held fixed; Polyak averaging; Adam) with their gradients written
  out as matmuls, ``threshold_backward`` / ``tanh_backward`` and bias sums, no autograd:
  preallocated buffers and ``out=`` kernels under ``torch.inference_mode``; the parameters, gradients
  and Adam moments as views into flat tensors, so that Adam is one fused kernel per network and
  Polyak averaging one ``lerp``; a ``train()`` call's batches drawn with one gather per pool and its
  target noise with one ``randn`` (the same numbers as one draw per update); the targets of the
  updates between two Polyak steps (the target networks do not change in between) as one batch;
  the logged losses with one synchronisation per call. Its parameters match the autograd update's
  to float32 rounding (tests/test_td3.py); ``update_impl="autograd"`` is the previous update (autograd
  with the critic frozen for the actor's backward, ``Adam(fused=True).step()``, one ``lerp``), which
  also runs where the hand-written one does not apply (other activations, features extractors or
  optimizers, batch norm, a GPU).

Inside a training run the update also flushes subnormal floats to zero (``flush_denormals``,
below): Adam moments that decay into the subnormal range take x86 arithmetic's slow path.

What the update costs against stock SB3 TD3 and the autograd update, what was tried and not kept,
and whole training runs: ``docs/performance.md`` (measured with ``scripts/bench/bench_update.py`` and
``scripts/bench/bench_train.py``).
"""

from __future__ import annotations

from uavnav_mj.core.extras import require

require("train", __name__)  # before the imports that need it: one line naming the extra

import functools
import math
from types import SimpleNamespace

import torch as th
import torch.nn.functional as F
from gymnasium import spaces
from stable_baselines3 import TD3
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, FlattenExtractor
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from uavnav_mj.train.buffers import MultiPoolReplayBuffer


class BatchedTwinCritic(BaseModel):
    """``n_critics`` MLP Q-functions Q_k(s, a) evaluated together; SB3's ``ContinuousCritic`` interface."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        net_arch: list[int],
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
        n_critics: int = 2,
        share_features_extractor: bool = True,
    ) -> None:
        super().__init__(observation_space, action_space, features_extractor=features_extractor,
                         normalize_images=normalize_images)
        if activation_fn is not nn.ReLU:
            raise ValueError(f"BatchedTwinCritic supports activation_fn=nn.ReLU only, got {activation_fn!r}")
        self.share_features_extractor = share_features_extractor
        self.n_critics = n_critics
        dims = [features_dim + int(math.prod(action_space.shape)), *net_arch, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(dims[:-1], dims[1:]):
            bound = 1.0 / math.sqrt(fan_in)
            self.weights.append(nn.Parameter(th.empty(n_critics, fan_in, fan_out).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(th.empty(n_critics, 1, fan_out).uniform_(-bound, bound)))

    def _mlp(self, x: th.Tensor, k: int | None = None) -> th.Tensor:
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            if k is not None:
                w, b = w[k:k + 1], b[k:k + 1]
            x = th.baddbmm(b, x, w)
            if i < last:
                x = F.relu(x)
        return x

    def q_all(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """All critics, shape ``(n_critics, batch, 1)``."""
        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        x = th.cat([features, actions], dim=1)
        return self._mlp(x.unsqueeze(0).expand(self.n_critics, -1, -1))

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        return tuple(self.q_all(obs, actions).unbind(0))

    def q1_forward(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        with th.no_grad():
            features = self.extract_features(obs, self.features_extractor)
        return self._mlp(th.cat([features, actions], dim=1).unsqueeze(0), k=0)[0]


class FastTD3Policy(TD3Policy):
    """SB3's TD3 policy with the critics in one :class:`BatchedTwinCritic`, and the fused Adam kernel
    (one kernel per step instead of a dozen per parameter tensor) unless other optimizer kwargs are given."""

    def __init__(self, *args, optimizer_kwargs: dict | None = None, **kwargs) -> None:
        if optimizer_kwargs is None and kwargs.get("optimizer_class", th.optim.Adam) is th.optim.Adam:
            optimizer_kwargs = {"fused": True}
        super().__init__(*args, optimizer_kwargs=optimizer_kwargs, **kwargs)

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> BatchedTwinCritic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return BatchedTwinCritic(**critic_kwargs).to(self.device)


UPDATE_IMPLS = ("auto", "manual", "autograd")

_threshold_backward = th.ops.aten.threshold_backward.grad_input  # grad * (out > 0): ReLU's backward
_tanh_backward = th.ops.aten.tanh_backward.grad_input  # grad * (1 - out^2)


@functools.cache
def _one_normal_draw_is_many(count: int, shape: tuple[int, ...]) -> bool:
    """Whether one ``randn((count, *shape))`` gives the numbers of ``count`` successive ``randn(shape)`` calls
    and leaves the generator where they leave it (torch's CPU normal sampler fills blocks of 16)."""
    g1, g2 = th.Generator().manual_seed(12345), th.Generator().manual_seed(12345)
    many = th.stack([th.randn(shape, generator=g1) for _ in range(count)])
    one = th.randn((count, *shape), generator=g2)
    return th.equal(many, one) and th.equal(th.randn(17, generator=g1), th.randn(17, generator=g2))


class _Unsupported(Exception):
    """The model is outside what :class:`_ManualUpdate` implements (the autograd update then runs)."""


def _mlp_linears(actor: nn.Module) -> list[nn.Linear]:
    """The Linear layers of SB3's TD3 actor ``mu`` (Linear, ReLU, ..., Linear, Tanh), checking that form."""
    mods = list(actor.mu)
    linears, acts = mods[0::2], mods[1::2]
    if (len(mods) < 4 or len(linears) != len(acts) or not all(type(m) is nn.Linear for m in linears)
            or not all(type(m) is nn.ReLU for m in acts[:-1]) or type(acts[-1]) is not nn.Tanh):
        raise _Unsupported(f"the actor is not a Linear/ReLU MLP with a tanh output: {actor.mu}")
    return linears


def _check_adam(opt: th.optim.Optimizer, params: list[nn.Parameter]) -> None:
    if type(opt) is not th.optim.Adam or len(opt.param_groups) != 1:
        raise _Unsupported(f"the optimizer is not a one-group torch.optim.Adam: {opt!r}")
    group = opt.param_groups[0]
    if (group["weight_decay"] or group["amsgrad"] or group["maximize"] or group["differentiable"]
            or group["decoupled_weight_decay"] or group["capturable"] or th.is_tensor(group["lr"])):
        raise _Unsupported("Adam with weight decay, amsgrad, maximize, differentiable, capturable or a tensor lr")
    if len(group["params"]) != len(params) or any(a is not b for a, b in zip(group["params"], params)):
        raise _Unsupported("the optimizer's parameters are not the module's")


class _ManualUpdate:
    """The TD3 update written out: forward passes, the critic's and the actor's gradients, Adam and Polyak
    averaging as a fixed sequence of matmuls and in-place elementwise kernels on preallocated buffers.

    The online parameters (critic, then actor) are views into one flat tensor, the targets' into a second,
    gradients and Adam's moments into three more (the optimizers' ``state`` holds those views, so SB3
    saves and loads them as usual): Adam is one fused kernel per network and Polyak averaging one ``lerp``
    for both. The gradients are those autograd computes for the autograd update's losses (the sum of the
    critics' MSE to the clipped double-Q target; minus the mean of Q1 at the actor's action, the critic held
    fixed), to float32 rounding (tests/test_td3.py).
    """

    def __init__(self, model: FastTD3) -> None:
        critic, actor = model.critic, model.actor
        self.modules = (critic, actor, model.critic_target, model.actor_target)
        if not isinstance(critic, BatchedTwinCritic) or not isinstance(model.critic_target, BatchedTwinCritic):
            raise _Unsupported("the critic is not a BatchedTwinCritic")
        space = model.observation_space
        if not isinstance(space, spaces.Box) or len(space.shape) != 1:
            raise _Unsupported(f"observations are not a flat Box: {space!r}")
        if not all(isinstance(m.features_extractor, FlattenExtractor) for m in self.modules):
            raise _Unsupported("a features extractor other than FlattenExtractor")
        if len(critic.weights) < 2:
            raise _Unsupported("a critic without hidden layers")
        linears, target_linears = _mlp_linears(actor), _mlp_linears(model.actor_target)
        c_params = [*critic.weights, *critic.biases]
        a_params = [p for m in linears for p in (m.weight, m.bias)]
        ct_params = [*model.critic_target.weights, *model.critic_target.biases]
        at_params = [p for m in target_linears for p in (m.weight, m.bias)]
        for module, listed in zip(self.modules, (c_params, a_params, ct_params, at_params)):
            if [id(p) for p in module.parameters()] != [id(p) for p in listed]:
                raise _Unsupported(f"unexpected parameters in {type(module).__name__}")
        online, target = c_params + a_params, ct_params + at_params
        if [p.shape for p in online] != [p.shape for p in target]:
            raise _Unsupported("the target networks differ in shape from the online ones")
        if any(p.dtype != th.float32 or p.device.type != "cpu" for p in online + target):
            raise _Unsupported("parameters not all float32 on the CPU")
        _check_adam(critic.optimizer, c_params)
        _check_adam(actor.optimizer, a_params)
        device = online[0].device
        sizes = [p.numel() for p in online]
        n_total, self.n_critic_params = sum(sizes), sum(sizes[:len(c_params)])
        offsets = [sum(sizes[:i]) for i in range(len(sizes))]

        def flat_views(flat: th.Tensor) -> list[th.Tensor]:
            return [flat[o:o + p.numel()].view(p.shape) for o, p in zip(offsets, online)]

        # Moments first: they are read from the optimizers' current state (if any) before it is replaced.
        self.P, self.T = th.empty(n_total, device=device), th.empty(n_total, device=device)
        self.G, self.M, self.V = (th.zeros(n_total, device=device) for _ in range(3))
        P, T, G, M, V = (flat_views(f) for f in (self.P, self.T, self.G, self.M, self.V))
        self.steps: list[list[th.Tensor]] = []
        for opt, params, sl in ((critic.optimizer, c_params, slice(0, len(c_params))),
                                (actor.optimizer, a_params, slice(len(c_params), None))):
            states = [opt.state.get(p, {}) for p in params]
            if all(states):
                if any(set(s) != {"step", "exp_avg", "exp_avg_sq"} for s in states):
                    raise _Unsupported("unexpected Adam state entries")
                step = float(states[0]["step"])
                if any(float(s["step"]) != step for s in states):
                    raise _Unsupported("Adam states at different steps")
                with th.no_grad():
                    for s, m, v in zip(states, M[sl], V[sl]):
                        m.copy_(s["exp_avg"])
                        v.copy_(s["exp_avg_sq"])
            elif any(states):
                raise _Unsupported("Adam state for some parameters only")
            else:
                step = 0.0
            steps = [th.tensor(step, dtype=th.float32, device=device) for _ in params]
            for p, st, m, v in zip(params, steps, M[sl], V[sl]):
                opt.state[p] = {"step": st, "exp_avg": m, "exp_avg_sq": v}
            self.steps.append(steps)
        with th.no_grad():
            for p, v in zip(online, P):
                v.copy_(p)
            for p, v in zip(target, T):
                v.copy_(p)
        for p, v in zip(online, P):
            p.data = v
        for p, v in zip(target, T):
            p.data = v
        self.params = online + target
        self.ptrs = [p.data_ptr() for p in self.params]
        self.m_probe = ((critic.optimizer, c_params[0], M[0]), (actor.optimizer, a_params[0], M[len(c_params)]))
        # what policy.set_training_mode(True) sets: the actor's and the critic's modules and the policy's flag
        self.train_flags = [*actor.modules(), *critic.modules(), model.policy]

        # Views of the flat tensors per layer: the critics' (k, in, out) weights in ``q``, the actor's in ``pi``
        self.q, self.pi = SimpleNamespace(), SimpleNamespace()
        n_layers = len(critic.weights)
        self.n_critics = critic.n_critics
        self.obs_dim = int(space.shape[0])
        self.act_dim = int(math.prod(model.action_space.shape))
        self.critic_dims = [int(w.shape[2]) for w in critic.weights]  # layer outputs; the last is 1
        self.actor_dims = [self.obs_dim] + [int(m.out_features) for m in linears]
        self.q.W, self.q.b = P[:n_layers], P[n_layers:len(c_params)]
        self.q.gW, self.q.gb = G[:n_layers], G[n_layers:len(c_params)]
        self.q.WT = [w.transpose(1, 2) for w in self.q.W]
        self.q.Wt, self.q.bt = T[:n_layers], T[n_layers:len(c_params)]
        a_views, g_views, t_views = P[len(c_params):], G[len(c_params):], T[len(c_params):]
        self.pi.A, self.pi.c = a_views[0::2], a_views[1::2]  # Linear weight (out, in), bias (out,)
        self.pi.AT = [a.t() for a in self.pi.A]
        self.pi.gA, self.pi.gc = g_views[0::2], g_views[1::2]
        self.pi.AtT, self.pi.ct = [a.t() for a in t_views[0::2]], t_views[1::2]
        # Q1 alone: critic 0's slices; and the rows of its first layer that multiply the action
        self.q.W0, self.q.b0 = [w[0] for w in self.q.W], [b[0] for b in self.q.b]
        self.q.W0T = [w.t() for w in self.q.W0]
        self.q.W0T_act = self.q.W0[0][self.obs_dim:].t()
        self.adam_tensors = [([self.P[sl]], [self.G[sl]], [self.M[sl]], [self.V[sl]], [])
                             for sl in (slice(0, self.n_critic_params), slice(self.n_critic_params, None))]
        self.batch: dict[int, SimpleNamespace] = {}
        self.inputs: dict[tuple[int, int], SimpleNamespace] = {}
        self.target_batch: dict[int, SimpleNamespace] = {}

    def valid(self, model: FastTD3) -> bool:
        """Whether the modules, their storage and the optimizers' state are still the ones built on."""
        mods = (model.critic, model.actor, model.critic_target, model.actor_target)
        return (all(a is b for a, b in zip(mods, self.modules))
                and [p.data_ptr() for p in self.params] == self.ptrs
                and all(opt is mod.optimizer and opt.state.get(p, {}).get("exp_avg") is m
                        for (opt, p, m), mod in zip(self.m_probe, mods)))

    def _buffers(self, n: int) -> SimpleNamespace:
        """Preallocated activations and gradients for a batch of ``n``."""
        buf = self.batch.get(n)
        if buf is None:
            k, device = self.n_critics, self.P.device
            buf = SimpleNamespace()
            buf.H = [th.empty(k, n, d, device=device) for d in self.critic_dims]  # last: Q (k, n, 1)
            buf.HT = [h.transpose(1, 2) for h in buf.H]
            buf.dH = [th.empty(k, n, d, device=device) for d in self.critic_dims[:-1]]
            buf.gQ = th.empty(k, n, 1, device=device)
            buf.H0, buf.dH0 = [h[0] for h in buf.H], [h[0] for h in buf.dH]
            buf.gw = th.empty(1, self.critic_dims[-2], device=device)
            buf.Ha = [th.empty(n, d, device=device) for d in self.actor_dims[1:]]  # last: pre-tanh (n, act)
            buf.dHa = [th.empty(n, d, device=device) for d in self.actor_dims[1:]]  # last: at the pre-tanh
            buf.dHaT = [g.t() for g in buf.dHa]
            buf.g_act = th.empty(n, self.act_dim, device=device)
            self.batch[n] = buf
        return buf

    def _target_buffers(self, m: int) -> SimpleNamespace:
        """Preallocated activations of the target networks for ``m`` rows (the batches of one or more updates)."""
        tb = self.target_batch.get(m)
        if tb is None:
            device = self.P.device
            tb = SimpleNamespace()
            tb.Ha = [th.empty(m, d, device=device) for d in self.actor_dims[1:]]
            tb.H = [th.empty(self.n_critics, m, d, device=device) for d in self.critic_dims]
            tb.y, tb.next_q = th.empty(m, 1, device=device), th.empty(m, 1, device=device)
            self.target_batch[m] = tb
        return tb

    def _inputs(self, s: int, n: int) -> SimpleNamespace:
        """Preallocated critic inputs of ``s`` updates of ``n`` rows: ``X[k]`` = (obs, action) of update k,
        ``Xn[k]`` = (next obs, smoothed target action), ``noise[k]``; and per-update views of ``X``."""
        key = (s, n)
        inp = self.inputs.get(key)
        if inp is None:
            k, o, device = self.n_critics, self.obs_dim, self.P.device
            d_in = o + self.act_dim
            inp = SimpleNamespace()
            inp.X, inp.Xn = th.empty(s, n, d_in, device=device), th.empty(s, n, d_in, device=device)
            inp.noise = th.empty(s, n, self.act_dim, device=device)
            inp.X_act = [x[:, o:] for x in inp.X]
            inp.Xe = [x.expand(k, n, d_in) for x in inp.X]
            inp.XeT = [x.transpose(1, 2) for x in inp.Xe]
            inp.one_draw = _one_normal_draw_is_many(s, (n, self.act_dim))
            inp.diff = th.empty(s, k, n, 1, device=device)  # the TD errors Q_k - y and Q1 at the actor's
            inp.q1 = th.empty(s, n, 1, device=device)  # actions, for the log
            self.inputs[key] = inp
        return inp

    def _adam(self, which: int, opt: th.optim.Optimizer, step: th.Tensor) -> None:
        """One Adam step (number ``step``) of the critic (0) or the actor (1) on its flat slice: torch's fused
        CPU kernel, which ``Adam(fused=True).step()`` runs on each parameter tensor."""
        group = opt.param_groups[0]
        th._fused_adam_(*self.adam_tensors[which], [step], lr=group["lr"], beta1=group["betas"][0],
                        beta2=group["betas"][1], weight_decay=0.0, eps=group["eps"], amsgrad=False,
                        maximize=False, grad_scale=None, found_inf=None)

    def run(self, model: FastTD3, gradient_steps: int, batch_size: int) -> tuple[float, float | None]:
        """``gradient_steps`` updates; returns the mean critic loss and actor loss (None without an actor update)
        over them, for the log.

        The updates' batches and target-smoothing noise are drawn first, all of them (the same generator
        calls in the same order as one ``sample()`` and one ``randn`` per update: nothing else draws from
        those generators in between), and their inputs laid out with one kernel per field."""
        rb = model.replay_buffer
        o, a, s = self.obs_dim, self.act_dim, gradient_steps
        if (isinstance(rb, MultiPoolReplayBuffer) and type(rb).sample is MultiPoolReplayBuffer.sample
                and model._vec_normalize_env is None):
            rows = th.from_numpy(rb.sample_rows_many(batch_size, s))
            obs, next_obs, act = rows[..., :o], rows[..., o:2 * o], rows[..., 2 * o:2 * o + a]
            rew, done, discounts = rows[..., 2 * o + a:2 * o + a + 1], rows[..., -1:], None
        else:
            data = [rb.sample(batch_size, env=model._vec_normalize_env) for _ in range(s)]
            obs, next_obs, act, rew, done = (
                th.stack([getattr(d, f).reshape(len(d.actions), -1) for d in data])
                for f in ("observations", "next_observations", "actions", "rewards", "dones"))
            discounts = None if data[0].discounts is None else th.stack([d.discounts for d in data])
        n = obs.shape[1]  # the pools may hold fewer rows than a batch
        buf, inp = self._buffers(n), self._inputs(s, n)
        critic_opt, actor_opt = model.critic.optimizer, model.actor.optimizer
        with th.inference_mode():
            if inp.one_draw:
                th.randn(inp.noise.shape, out=inp.noise)
            else:
                for noise in inp.noise:
                    th.randn(noise.shape, out=noise)
            inp.noise.mul_(model.target_policy_noise).clamp_(-model.target_noise_clip, model.target_noise_clip)
            th.cat((obs, act), dim=2, out=inp.X)
            inp.Xn[..., :o].copy_(next_obs)
            # (1 - done) * gamma (or the n-step discounts), then target = reward + that * min_k Q'_k
            discount = (1.0 - done).mul_(model.gamma if discounts is None else discounts)
            # Adam's step numbers for this call's updates; the parameters' state["step"] get the last at the end
            first, delay = model._n_updates + 1, model.policy_delay
            n_actor = (first + s - 1) // delay - (first - 1) // delay
            critic_steps = (self.steps[0][0] + th.arange(1, s + 1)).unbind()
            actor_steps = (self.steps[1][0] + th.arange(1, n_actor + 1)).unbind()
            k = n_done = 0  # updates done, actor updates done
            while k < s:
                # The target networks stay as they are up to and including the next update that averages
                # them (every policy_delay-th): those updates' targets are computed together.
                g = min(s - k, (-(model._n_updates + 1)) % model.policy_delay + 1)
                y = self._targets(self._target_buffers(g * n), inp, k, g, next_obs[k:k + g], rew[k:k + g],
                                  discount[k:k + g])
                for j in range(k, k + g):
                    model._n_updates += 1
                    self._critic_step(buf, inp, j, y[j - k])
                    self._adam(0, critic_opt, critic_steps[j])
                    if model._n_updates % delay == 0:
                        self._actor_step(buf, inp, j, obs[j], n_done)
                        self._adam(1, actor_opt, actor_steps[n_done])
                        n_done += 1
                        self.T.lerp_(self.P, model.tau)
                k += g
            for steps, done_steps in zip(self.steps, (critic_steps, actor_steps)):
                if done_steps:
                    th._foreach_copy_(steps, [done_steps[-1]] * len(steps))
            # sum over critics of F.mse_loss(Q_k, target), and -Q1.mean(), as in SB3, averaged over the updates
            diff, q1 = inp.diff.view(-1), inp.q1[:n_done].view(-1)
            sums = th.stack((th.dot(diff, diff), q1.sum())).tolist()
        critic_loss = sums[0] / diff.numel() * self.n_critics
        return critic_loss, (-sums[1] / q1.numel() if n_done else None)

    def _targets(self, tb: SimpleNamespace, inp: SimpleNamespace, k: int, g: int, next_obs: th.Tensor,
                 rew: th.Tensor, discount: th.Tensor) -> th.Tensor:
        """The critics' targets of updates ``k .. k + g - 1`` (shape ``(g, n, 1)``), as one batch: the target
        actor's action plus the clipped noise, clipped; reward + discount * the least of the target critics."""
        m = g * next_obs.shape[1]
        last = len(self.q.Wt) - 1
        x = next_obs.reshape(m, -1)
        for j, (wT, c) in enumerate(zip(self.pi.AtT, self.pi.ct)):
            th.addmm(c, x, wT, out=tb.Ha[j])
            x = tb.Ha[j].relu_() if j < len(self.pi.AtT) - 1 else tb.Ha[j].tanh_()
        xn = inp.Xn[k:k + g].view(m, -1)
        th.add(x, inp.noise[k:k + g].view(m, -1), out=xn[:, self.obs_dim:]).clamp_(-1.0, 1.0)
        x = xn.expand(self.n_critics, *xn.shape)
        for i, (w, b) in enumerate(zip(self.q.Wt, self.q.bt)):
            x = th.baddbmm(b, x, w, out=tb.H[i])
            if i < last:
                x.relu_()
        th.amin(x, dim=0, out=tb.next_q)
        th.addcmul(rew.reshape(m, 1), discount.reshape(m, 1), tb.next_q, out=tb.y)
        return tb.y.view(g, -1, 1)

    def _critic_step(self, buf: SimpleNamespace, inp: SimpleNamespace, k: int, y: th.Tensor) -> None:
        n = y.shape[0]
        last = len(self.q.W) - 1
        # The critics on the batch, and the gradient of sum_k mean_b (Q_k - y)^2.
        x = inp.Xe[k]
        for i, (w, b) in enumerate(zip(self.q.W, self.q.b)):
            x = th.baddbmm(b, x, w, out=buf.H[i])
            if i < last:
                x.relu_()
        diff = th.sub(x, y, out=inp.diff[k])
        g = th.mul(diff, 2.0 / n, out=buf.gQ)
        for i in range(last, -1, -1):
            th.bmm(buf.HT[i - 1] if i else inp.XeT[k], g, out=self.q.gW[i])
            th.sum(g, dim=1, keepdim=True, out=self.q.gb[i])
            if i:
                th.bmm(g, self.q.WT[i], out=buf.dH[i - 1])
                g = _threshold_backward(buf.dH[i - 1], buf.H[i - 1], 0, grad_input=buf.dH[i - 1])

    def _actor_step(self, buf: SimpleNamespace, inp: SimpleNamespace, k: int, obs: th.Tensor, slot: int) -> None:
        n = obs.shape[0]
        la, lc = len(self.pi.A) - 1, len(self.q.W) - 1
        # The actor's action, written next to the observation in X (the critic's backward is done with X).
        x = obs
        for j, (wT, c) in enumerate(zip(self.pi.AT, self.pi.c)):
            th.addmm(c, x, wT, out=buf.Ha[j])
            x = buf.Ha[j].relu_() if j < la else th.tanh(buf.Ha[j], out=inp.X_act[k])
        action, x = inp.X_act[k], inp.X[k]
        for i in range(lc):
            x = th.addmm(self.q.b0[i], x, self.q.W0[i], out=buf.H0[i]).relu_()
        th.addmm(self.q.b0[lc], x, self.q.W0[lc], out=inp.q1[slot])
        # d(-mean Q1)/d(action) through the (fixed) first critic, then through the actor.
        th.mul(self.q.W0T[lc], -1.0 / n, out=buf.gw)
        g = _threshold_backward(buf.gw.expand(n, -1), buf.H0[lc - 1], 0, grad_input=buf.dH0[lc - 1])
        for i in range(lc - 1, 0, -1):
            th.mm(g, self.q.W0T[i], out=buf.dH0[i - 1])
            g = _threshold_backward(buf.dH0[i - 1], buf.H0[i - 1], 0, grad_input=buf.dH0[i - 1])
        th.mm(g, self.q.W0T_act, out=buf.g_act)
        g = _tanh_backward(buf.g_act, action, grad_input=buf.dHa[la])
        for j in range(la, -1, -1):
            th.mm(buf.dHaT[j], buf.Ha[j - 1] if j else obs, out=self.pi.gA[j])
            th.sum(g, dim=0, out=self.pi.gc[j])
            if j:
                th.mm(g, self.pi.A[j], out=buf.dHa[j - 1])
                g = _threshold_backward(buf.dHa[j - 1], buf.Ha[j - 1], 0, grad_input=buf.dHa[j - 1])


class FastTD3(TD3):
    """SB3 TD3 with the batched critic and a leaner update (see the module docstring).

    ``update_impl``: ``"auto"`` (default) runs the hand-written update (:class:`_ManualUpdate`) where it
    applies (MLP actor and :class:`BatchedTwinCritic` with ReLU, flat 1-D observations, plain Adam) and
    the autograd update otherwise; ``"manual"`` requires the hand-written one; ``"autograd"`` is the
    autograd update (the reference the hand-written one is tested against).

    ``flush_denormals`` (default True): the update runs with subnormal floats flushed to zero
    (``torch.set_flush_denormal``, switched off again after every ``train()`` call, so nothing else
    on the calling thread, the physics included, is affected; a checkpoint saved before this option
    resumes with it on). The setting is per thread: with ``torch_threads`` > 1, torch's intra-op
    threads keep the setting of the moment they were created (flushing if that was inside a
    ``train()`` call, for every later torch op they run); the shipped runs use one thread. The Adam
    moments of parameters whose gradients have died out (dead ReLU units) decay through the
    subnormal range, where x86 arithmetic is ~10x slower: in a 6e5-step run a third of the critic's
    and half of the actor's moments were subnormal, and the fused Adam kernel took ~280 us instead
    of ~35 us. Values below 1.2e-38 are then zero; ``False`` is the arithmetic of runs trained
    before this option (IEEE subnormals).
    """

    policy_aliases = {"MlpPolicy": FastTD3Policy}  # noqa: RUF012 (SB3 declares it a ClassVar)

    def __init__(self, *args, update_impl: str = "auto", flush_denormals: bool = True, **kwargs) -> None:
        if update_impl not in UPDATE_IMPLS:
            raise ValueError(f"update_impl must be one of {UPDATE_IMPLS}, got {update_impl!r}")
        self.update_impl = update_impl
        self.flush_denormals = bool(flush_denormals)
        self._manual: _ManualUpdate | None = None
        super().__init__(*args, **kwargs)

    @property
    def manual_update(self) -> _ManualUpdate | None:
        """The hand-written update's state, built by the first ``train()`` that runs it (``None``: no
        update has run it, e.g. the model cannot, or ``update_impl="autograd"``)."""
        return self._manual

    @property
    def updates(self) -> int:
        """Gradient updates done so far (SB3's ``n_updates``)."""
        return self._n_updates

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_manual"]

    def _setup_model(self) -> None:
        super()._setup_model()
        self._manual = None
        if self.critic_batch_norm_stats or self.actor_batch_norm_stats:
            raise ValueError("FastTD3 does not support batch-norm layers")

    def _manual_update(self) -> _ManualUpdate | None:
        """The hand-written update's state, (re)built when the modules, their storage or the optimizers'
        state changed since the last call (``load``, ``set_parameters``, a new optimizer)."""
        impl = getattr(self, "update_impl", "auto")  # models saved before update_impl existed
        if impl == "autograd":
            return None
        manual = getattr(self, "_manual", None)
        if manual is not None and manual.valid(self):
            return manual
        try:
            self._manual = _ManualUpdate(self)
        except _Unsupported as exc:
            if impl == "manual":
                raise ValueError(f"update_impl='manual' cannot run this model: {exc}") from None
            self._manual = None
        return self._manual

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        if gradient_steps < 1:
            return
        flushing = self.flush_denormals and th.set_flush_denormal(True)  # False where the CPU cannot flush
        try:
            self._train(gradient_steps, batch_size)
        finally:
            if flushing:
                th.set_flush_denormal(False)

    def _train(self, gradient_steps: int, batch_size: int) -> None:
        manual = self._manual_update()
        if manual is None:
            self._train_autograd(gradient_steps, batch_size)
            return
        for module in manual.train_flags:  # = self.policy.set_training_mode(True), without its recursion
            module.training = True
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        critic_loss, actor_loss = manual.run(self, gradient_steps, batch_size)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if actor_loss is not None:
            self.logger.record("train/actor_loss", actor_loss)
        self.logger.record("train/critic_loss", critic_loss)

    def _train_autograd(self, gradient_steps: int, batch_size: int) -> None:
        """The update with autograd and the optimizers' ``step`` (the reference for :class:`_ManualUpdate`)."""
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        critic_params = list(self.critic.parameters())
        critic_target_params = list(self.critic_target.parameters())
        actor_params = list(self.actor.parameters())
        actor_target_params = list(self.actor_target.parameters())
        n_critics = self.critic.n_critics
        critic_losses, actor_losses = [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            discounts = data.discounts if data.discounts is not None else self.gamma
            with th.no_grad():
                noise = th.randn_like(data.actions).mul_(self.target_policy_noise)
                noise.clamp_(-self.target_noise_clip, self.target_noise_clip)
                next_actions = (self.actor_target(data.next_observations) + noise).clamp_(-1.0, 1.0)
                next_q = self.critic_target.q_all(data.next_observations, next_actions).amin(dim=0)
                target_q = data.rewards + (1.0 - data.dones) * discounts * next_q
            current_q = self.critic.q_all(data.observations, data.actions)
            # = sum over critics of F.mse_loss(Q_k, target), as in SB3
            critic_loss = F.mse_loss(current_q, target_q.unsqueeze(0).expand_as(current_q)) * n_critics
            self.critic.optimizer.zero_grad(set_to_none=True)
            critic_loss.backward()
            self.critic.optimizer.step()
            critic_losses.append(critic_loss.detach())

            if self._n_updates % self.policy_delay == 0:
                for p in critic_params:
                    p.requires_grad_(False)
                actor_loss = -self.critic.q1_forward(data.observations, self.actor(data.observations)).mean()
                self.actor.optimizer.zero_grad(set_to_none=True)
                actor_loss.backward()
                self.actor.optimizer.step()
                for p in critic_params:
                    p.requires_grad_(True)
                actor_losses.append(actor_loss.detach())
                with th.no_grad():
                    th._foreach_lerp_(critic_target_params, critic_params, self.tau)
                    th._foreach_lerp_(actor_target_params, actor_params, self.tau)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if actor_losses:
            self.logger.record("train/actor_loss", th.stack(actor_losses).mean().item())
        self.logger.record("train/critic_loss", th.stack(critic_losses).mean().item())
