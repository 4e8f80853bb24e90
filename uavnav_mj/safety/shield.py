"""A model-predictive safety shield: the last word on every command of our filters.

The CLF-CBF-QP of :mod:`uavnav_mj.safety.cbf` is a *velocity-level* barrier. The quadrotor does not fly
the velocity it is given: it follows it with a lag, a dead time and an acceleration limit
(:mod:`uavnav_mj.safety.vehicle`), so a velocity barrier is not forward invariant for it, and an
infeasible QP has no safe answer at all. The shield closes both gaps with a backup-set argument:

* **Prediction.** Every candidate command ``u`` is held from the next actuation on and rolled
  forward over ``horizon`` (2 s: longer than braking from 5 m/s, 1.3 s, plus the delay) on the
  identified model, in closed form (``VehicleModel.rollout``), while the command being executed
  acts for the dead time.
* **Obstacles as bounded-speed sets.** A moving cylinder can reflect at any instant, so its future
  is not a line: at time t it lies anywhere within ``speed * t`` of its centre now. A command is
  *admissible* if, at every instant of the horizon, the UAV's sphere stays outside every such disc
  by ``clearance`` plus the model's measured error bound (``error_rate * t``), and its centre stays
  ``wall_clearance`` inside the arena.
* **Choice.** The nominal command (the QP's answer, or its fallback's) is kept if admissible.
  Otherwise the admissible candidate nearest to it is flown: the nominal scaled down, 24 headings
  at four speeds, zero, and the previous command. Because every candidate includes evasive ones
  at full speed in all directions (a stopped UAV is still hit by a 2 m/s cylinder; the UAV flies
  5 m/s), there is almost always one. If no candidate can be held on or braked from, each may
  count on the evasive backups too (``evasive_backups``: eight headings at full speed; a backup is
  only a certificate, and a richer set of them certifies more commands).
* **No admissible command** (:meth:`Shield.least_unsafe`). The decision is counted (``unsafe``):
  a safety loss is never silent. The (command, backup) pairs that miss the obstacles' most likely
  future (each moving on at its present velocity, no growth, bare distance) compete alone if
  there are any; among them, or among all with that violation added (``likely_weight``), the
  least violation of the sets (summed over the horizon, discounted by ``urgency``) wins: the
  choice should not trade a collision with what is coming now for a smaller violation of what
  merely could come. No candidate that reverses the command (or, after a brake, the velocity)
  being flown competes, and after an unsafe decision the command being flown is kept while its
  score is within ``commit`` of the best: the flip-flop between opposite escapes on successive
  decisions, seen in attacked episodes, spends the acceleration on none of them.

Why it is invariant (up to the model's error bound): a command admissible now is, one decision
later, still admissible along the rest of its horizon (the obstacle sets only shrink when seen
again: their growth restarts from the new measurement); re-checking it is the backup, so the
shield only has no answer when the horizon's last 0.1 s is new trouble.

Cost: with numba, the margins come from :mod:`uavnav_mj.safety.shieldloop` (one compiled call per
batch of candidates, no (C, B, T, N) temporaries). When neither the hold nor the brake certifies a
candidate, one compiled pass does the evasive search and, if that fails too, scores the fallback's
pairs from their rollouts, cutting short each pair that can no longer win (a score only falls along
the horizon): the same choice without the two (C, B, T) profiles. The NumPy code below is the
reference it is tested against (``Shield(compiled=False)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavnav_mj.safety import shieldloop
from uavnav_mj.safety.params import LIKELY_KEEP_TIE, ShieldParams
from uavnav_mj.safety.vehicle import IDENTIFIED, VehicleModel


@dataclass(frozen=True)
class Obstacles:
    """Circles for the shield: centres (n, 2), radii (n,), speed bounds (n,) (0: static) and,
    optionally, the velocities they are seen moving at now (n, 2; default: at rest).

    The prediction reads ``drift`` (n, 2; default none): each centre moves on at it while its disc
    grows at ``speeds``. The bounded-speed sets have no drift; :meth:`likely` has no growth."""

    centres: np.ndarray
    radii: np.ndarray
    speeds: np.ndarray
    velocities: np.ndarray | None = None
    drift: np.ndarray | None = None

    @staticmethod
    def empty() -> Obstacles:
        return Obstacles(np.zeros((0, 2)), np.zeros(0), np.zeros(0))

    def subset(self, keep: np.ndarray) -> Obstacles:
        return Obstacles(self.centres[keep], self.radii[keep], self.speeds[keep],
                         None if self.velocities is None else self.velocities[keep],
                         None if self.drift is None else self.drift[keep])

    def likely(self) -> Obstacles:
        """The most likely future instead of the bounded-speed sets: every circle keeps its
        present velocity over the horizon (no reflection), with no growth."""
        vel = np.zeros_like(self.centres) if self.velocities is None else self.velocities
        return Obstacles(self.centres, self.radii, np.zeros_like(self.speeds), vel, vel)


@dataclass
class ShieldDecision:
    """What the shield did at one decision."""

    command: np.ndarray
    overridden: bool
    safe: bool
    margin: float
    """worst-case margin of the flown command over the horizon (>= 0: admissible), m"""
    nominal_margin: float
    backup: np.ndarray | None = None
    """the command the flown one is certified with for after this decision (held, braking, or evasive)"""


@dataclass
class ShieldStats:
    checks: int = 0
    overrides: int = 0
    unsafe: int = 0
    """decisions with no admissible candidate (the best one was flown)"""
    reversals: int = 0
    """nominals that reversed the command being flown, braked first"""
    evasive: int = 0
    """overrides certified only by an evasive backup of the candidate (no hold, no braking)"""
    likely: int = 0
    """unsafe decisions that also weighed the obstacles' likely motion"""


class Shield:
    """Checks a nominal command against the identified model and bounded-speed obstacle sets."""

    CHUNK = 25
    """candidates rolled out at once when the nominal is replaced"""

    def __init__(self, params: ShieldParams | None = None, model: VehicleModel | None = None,
                 compiled: bool | None = None) -> None:
        self.params = params or ShieldParams()
        self.model = model or IDENTIFIED
        if compiled and not shieldloop.AVAILABLE:
            raise RuntimeError(f"compiled=True, but the compiled shield is not available: {shieldloop.REASON}")
        self.compiled = shieldloop.AVAILABLE if compiled is None else bool(compiled)
        """whether margins come from :mod:`uavnav_mj.safety.shieldloop` (default: where numba is) or the
        NumPy reference below"""
        m = self.model
        self._model_row = np.array([m.k, m.delay, m.accel_max, m.error_rate, m.error_per_change])
        if self.compiled:
            shieldloop.warm()
        p = self.params
        n = round(p.horizon / p.step)
        self.times = p.step * np.arange(1, n + 1)
        ang = 2.0 * math.pi * np.arange(p.n_headings) / p.n_headings
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        self._unit_candidates = np.concatenate([(s * dirs) for s in p.speeds] + [np.zeros((1, 2))])
        self.stats = ShieldStats()
        self._u_now = np.zeros(2)
        self._backup = np.zeros(2)
        self._unsafe_before = False
        self._evasive = dirs[:: max(1, p.n_headings // 8)]
        turn = np.radians(np.concatenate([np.asarray(p.turns, float), -np.asarray(p.turns, float)]))
        self._turns = np.stack([np.stack([np.cos(turn), -np.sin(turn)], -1),
                                np.stack([np.sin(turn), np.cos(turn)], -1)], 1)  # (K, 2, 2) rotations

    @property
    def command(self) -> np.ndarray:
        """The command flown since the last decision (certified then), m/s."""
        return self._u_now

    def reset(self, velocity: np.ndarray | None = None) -> None:
        self.stats = ShieldStats()
        self._u_now = np.zeros(2) if velocity is None else np.asarray(velocity, float).copy()
        self._backup = self._u_now.copy()
        self._unsafe_before = False

    def margins(self, position: np.ndarray, velocity: np.ndarray, candidates: np.ndarray, obstacles: Obstacles,
                arena: tuple[float, float], r_uav: float, period: float = 0.1,
                backups: np.ndarray | None = None) -> np.ndarray:
        """Worst-case margin (C,) of each candidate over the horizon with its best backup, m
        (>= 0: admissible)."""
        prof = self.margin_profile(position, velocity, candidates, obstacles, arena, r_uav, period, backups)
        return prof.min(axis=2).max(axis=1)

    def evasive_backups(self, v_max: float) -> np.ndarray:
        """The evasive backups (B', 2): eight headings at full speed (every ``n_headings // 8``-th of
        the candidates' headings), which ``evasive_backups`` lets a candidate count on."""
        return self._evasive * v_max

    def backups_for(self, candidates: np.ndarray, extra: np.ndarray | None = None) -> np.ndarray:
        """(C, B, 2): for each candidate, itself held on, full braking, and ``extra`` (B', 2)."""
        cands = np.asarray(candidates, float)
        cols = [cands[:, None], np.zeros((len(cands), 1, 2))]
        if extra is not None and len(extra):
            cols.append(np.broadcast_to(np.asarray(extra, float)[None], (len(cands), len(extra), 2)))
        return np.concatenate(cols, axis=1)

    def margin_profile(self, position: np.ndarray, velocity: np.ndarray, candidates: np.ndarray,
                       obstacles: Obstacles, arena: tuple[float, float], r_uav: float, period: float = 0.1,
                       backups: np.ndarray | None = None, buffers: bool = True) -> np.ndarray:
        """Worst-case margin (C, B, T) at each time of the horizon of each candidate flown for one
        decision ``period`` and then each of its backups (default: ``backups_for(candidates)``), m.
        ``buffers=False``: the bare distance on the model, without ``clearance``,
        ``wall_clearance`` and the model's error bound."""
        p, t = self.params, self.times
        cands = np.asarray(candidates, float)
        bk = self.backups_for(cands) if backups is None else np.asarray(backups, float)
        clearance, wall = (p.clearance, p.wall_clearance) if buffers else (0.0, 0.0)
        model_row = self._model_row if buffers else np.concatenate([self._model_row[:3], [0.0, 0.0]])
        if self.compiled:
            return shieldloop.margin_profile(*self._compiled_args(position, velocity, cands, bk, obstacles, arena,
                                                                  r_uav, period, clearance, wall, model_row))
        pos = self.model.rollout_switch(position, velocity, self._u_now, cands, bk, period, t)  # (C, B, T, 2)
        v0 = np.asarray(velocity, float)
        change = np.maximum(np.hypot(*(cands - v0).T)[:, None], np.hypot(bk[..., 0] - v0[0], bk[..., 1] - v0[1]))
        err = (model_row[3] + model_row[4] * change)[..., None] * t  # (C, B, T)
        w, h = arena
        x, y = pos[..., 0], pos[..., 1]
        worst = np.minimum(np.minimum(x, w - x), np.minimum(y, h - y)) - wall - err
        if len(obstacles.radii):
            c, r, s = obstacles.centres, obstacles.radii, obstacles.speeds
            if obstacles.drift is None:
                dx = x[..., None] - c[:, 0]
                dy = y[..., None] - c[:, 1]
            else:  # centres moving on: (T, N)
                vel = obstacles.drift
                dx = x[..., None] - (c[:, 0] + vel[:, 0] * t[:, None])
                dy = y[..., None] - (c[:, 1] + vel[:, 1] * t[:, None])
            dist = np.sqrt(dx * dx + dy * dy)  # (C, B, T, N)
            need = (r + r_uav + clearance) + s[None, :] * t[:, None]  # (T, N)
            worst = np.minimum(worst, (dist - need).min(axis=-1) - err)
        return worst

    def _compiled_args(self, position, velocity, cands, bk, obstacles, arena, r_uav, period, clearance, wall,
                       model_row) -> tuple:
        """The arguments of ``shieldloop``'s kernels, as float64 arrays."""
        return (np.asarray(position, float), np.asarray(velocity, float), self._u_now, cands,
                np.array(np.broadcast_to(bk, (len(cands),) + bk.shape[-2:]), order="C"),  # writable: one signature
                float(period), self.times,
                model_row, np.array([arena[0], arena[1], wall], float),
                *self._obstacle_args(obstacles, r_uav, clearance))

    @staticmethod
    def _obstacle_args(obstacles: Obstacles, r_uav: float, clearance: float) -> tuple:
        """The obstacles as the kernels take them: centres (N, 2), radius + r_uav + ``clearance`` (N,),
        the growth speeds (N,) and the drift (N, 2)."""
        c = obstacles.centres
        drift = np.zeros_like(c) if obstacles.drift is None else obstacles.drift
        return (np.ascontiguousarray(c, float).reshape(-1, 2),
                np.asarray(obstacles.radii + r_uav + clearance, float).reshape(-1),
                np.asarray(obstacles.speeds, float).reshape(-1), np.ascontiguousarray(drift, float).reshape(-1, 2))

    def first_admissible(self, position: np.ndarray, velocity: np.ndarray, candidates: np.ndarray,
                         obstacles: Obstacles, arena: tuple[float, float], r_uav: float, period: float,
                         backups: np.ndarray) -> tuple[int, float, int] | None:
        """The first of ``candidates`` (in order) that is admissible with one of its ``backups`` (C, B,
        2): (its index, its margin with its best backup, that backup's index), or None. Compiled, the
        pairs that cannot change the answer are cut short (``shieldloop.first_admissible``); the
        reference rolls out ``CHUNK`` candidates at a time."""
        cands = np.asarray(candidates, float)
        if self.compiled:
            p = self.params
            c, m, b = shieldloop.first_admissible(*self._compiled_args(
                position, velocity, cands, np.asarray(backups, float), obstacles, arena, r_uav, period, p.clearance,
                p.wall_clearance, self._model_row))
            return None if c < 0 else (c, m, b)
        for lo in range(0, len(cands), self.CHUNK):
            sl = slice(lo, lo + self.CHUNK)
            found = self.first_of(self.margin_profile(position, velocity, cands[sl], obstacles, arena, r_uav,
                                                      period, backups[sl]).min(axis=2))
            if found is not None:
                return lo + found[0], found[1], found[2]
        return None

    @staticmethod
    def first_of(pair: np.ndarray) -> tuple[int, float, int] | None:
        """From the pairs' worst margins (C, B): the first candidate with a backup >= 0, its best
        margin and the first backup that has it, or None."""
        best_b = pair.argmax(axis=1)
        m = pair[np.arange(len(best_b)), best_b]
        if not (m >= 0.0).any():
            return None
        i = int(np.flatnonzero(m >= 0.0)[0])
        return i, float(m[i]), int(best_b[i])

    def candidates(self, nominal: np.ndarray, v_max: float) -> np.ndarray:
        """The commands tried when ``nominal`` is not admissible (C, 2): the nominal scaled to 3/4,
        1/2 and 1/4, turned by each of ``turns`` either way, ``n_headings`` headings at each of
        ``speeds`` x v_max, zero, the command being flown and its backup."""
        nominal = np.asarray(nominal, float)
        return np.concatenate([nominal[None] * np.array([[0.75], [0.5], [0.25]]), self._turns @ nominal,
                               self._unit_candidates * v_max, self._u_now[None], self._backup[None]])

    def relevant(self, position: np.ndarray, obstacles: Obstacles, v_max: float) -> Obstacles:
        """The obstacles the UAV or their sets can reach within the horizon."""
        if not len(obstacles.radii):
            return obstacles
        p = self.params
        gap = np.hypot(*(obstacles.centres - position).T) - obstacles.radii
        m = self.model
        reach = ((v_max + obstacles.speeds + m.error_rate + m.error_per_change * 2 * v_max) * p.horizon
                 + p.clearance + p.reach_margin)
        keep = gap < reach
        return obstacles.subset(keep)

    def least_unsafe(self, cands: np.ndarray, prof: np.ndarray, likely: np.ndarray | None = None,
                     velocity: np.ndarray | None = None) -> tuple[int, int]:
        """The (candidate, backup) indices to fly when none is admissible, from the margin profiles
        (C, B, T) against the sets and, optionally, against the likely motion.

        The score is the violation summed over the horizon and discounted by ``urgency`` (one 1 s
        away can still be undone by a later decision, one now cannot), the largest worst-case margin
        breaking ties. ``likely`` is the bare distance (no buffers) to the likely motion: the pairs
        that miss it compete alone, if there are any (a collision with what is coming now weighs
        beyond a violation of what merely could come); if none does, ``likely_weight`` times its
        discounted violation is added. With
        ``unsafe_no_reversal``, candidates that reverse the command being flown (or, when that is
        slower than ``reversal_speed``, the ``velocity`` flown) do not compete unless all do: the
        model mispredicts reversals (see ``reversal_speed``), and flip-flopping between opposite
        escapes, directly or through a zero command, spends the acceleration on none of them.
        After an unsafe decision the command being flown is kept while its score is within
        ``commit`` (a fraction) of the best."""
        p = self.params
        weight = np.exp(-self.times / p.urgency)
        rev = self._reversed(cands, velocity)
        if self.compiled and len(self.times) <= 128 and not p.likely_keep:  # the same numbers, compiled
            score = shieldloop.unsafe_scores(prof, likely if p.likely_weight else None, weight, p.likely_weight,
                                             p.likely_buffer)
        else:
            score = (np.minimum(prof, 0.0) * weight).sum(axis=2) + 1e-3 * prof.min(axis=2)  # (C, B)
            if likely is not None and p.likely_weight and p.likely_keep > 0.0:
                # keep away from the likely motion first, up to ``likely_keep``; the sets decide among
                # the pairs that keep about the most
                # (over the candidates that may compete: a reversal kept out would void the choice)
                key = np.minimum(likely.min(axis=2), p.likely_keep)
                top = key.max() if rev is None else key[~rev].max()
                score = np.where(key >= top - LIKELY_KEEP_TIE, score, -np.inf)
            elif likely is not None and p.likely_weight:
                clear = likely.min(axis=2) >= p.likely_buffer
                if clear.any():  # some pairs miss everything as it moves now: only they compete
                    score = np.where(clear, score, -np.inf)
                else:
                    score = score + p.likely_weight * (np.minimum(likely, 0.0) * weight).sum(axis=2)
        return self._choose(cands, score, rev, self._held(cands))

    def _reversed(self, cands: np.ndarray, velocity: np.ndarray | None) -> np.ndarray | None:
        """The candidates kept out of the fallback's choice as reversals (C,), or None if none is."""
        p = self.params
        rs = p.reversal_speed
        ref = self._u_now
        if velocity is not None and float(np.hypot(*ref)) < rs:
            ref = np.asarray(velocity, float)
        if p.unsafe_no_reversal and rs and float(np.hypot(*ref)) >= rs:
            rev = (cands @ ref < 0.0) & (np.hypot(*cands.T) >= rs)
            if not rev.all():
                return rev
        return None

    def _held(self, cands: np.ndarray) -> int | None:
        """The index of the command being flown among ``cands`` when ``commit`` may keep it, else None."""
        if self._unsafe_before and self.params.commit > 0.0:
            held = np.flatnonzero(np.all(cands == self._u_now, axis=1))
            if len(held):
                return int(held[0])
        return None

    def _choose(self, cands: np.ndarray, score: np.ndarray, rev: np.ndarray | None,
                held: int | None) -> tuple[int, int]:
        """``least_unsafe``'s choice from the pairs' scores (C, B): no reversal (``rev``, from
        ``_reversed``), the best pair, the command being flown (``held``, from ``_held``) while
        within ``commit``."""
        if rev is not None:
            score = np.where(rev[:, None], -np.inf, score)
        best_b = score.argmax(axis=1)
        per = score[np.arange(len(cands)), best_b]
        j = int(np.argmax(per))
        # hold on to the escape chosen one decision ago (the command being flown) unless another
        # is clearly better: every prediction assumes its command held, which only a committed
        # choice makes true
        if held is not None and per[held] >= per[j] * (1.0 + self.params.commit) > -np.inf:
            j = held
        return j, int(best_b[j])

    def _unsafe_compiled(self, position: np.ndarray, velocity: np.ndarray, cands: np.ndarray, bk: np.ndarray,
                         obs: Obstacles, likely: Obstacles | None, arena: tuple[float, float], r_uav: float,
                         period: float, search: bool) -> tuple[tuple[int, float, int] | None, tuple | None]:
        """With ``search``, ``first_of`` on the margin profiles of ``cands`` with backups ``bk``; if
        that finds nothing (or without ``search``), ``least_unsafe`` on them and on ``likely``'s; all
        without computing the profiles (``shieldloop.least_unsafe``: only the pairs that can win are
        finished). Returns (first_of's answer, None), or (None, (candidate, backup, the candidate's
        margin with its best backup))."""
        p = self.params
        args = self._compiled_args(position, velocity, cands, bk, obs, arena, r_uav, period, p.clearance,
                                   p.wall_clearance, self._model_row)
        lk = None
        if likely is not None:  # its centres are the sets' (``Obstacles.likely``); no buffers, no model error
            _, need0, speeds, drift = self._obstacle_args(likely, r_uav, 0.0)
            lk = (np.concatenate([self._model_row[:3], [0.0, 0.0]]), np.array([arena[0], arena[1], 0.0]), need0,
                  speeds, drift)
        rev, held = self._reversed(cands, velocity), self._held(cands)
        exact = np.zeros(len(cands), bool)
        if held is not None:
            exact[held] = True
        found, score = shieldloop.least_unsafe(*args, lk, np.exp(-self.times / p.urgency), p.likely_weight,
                                               np.ones(len(cands), bool) if rev is None else ~rev, exact, search,
                                               p.likely_buffer)
        if found is not None:
            return found, None
        j, b = self._choose(cands, score, rev, held)
        prof = self.margin_profile(position, velocity, cands[j:j + 1], obs, arena, r_uav, period, bk[j:j + 1])
        return None, (j, b, float(prof[0].min(axis=1).max()))

    def __call__(self, nominal: np.ndarray, position: np.ndarray, velocity: np.ndarray, obstacles: Obstacles,
                 arena: tuple[float, float], r_uav: float, v_max: float, period: float = 0.1) -> ShieldDecision:
        """The command to fly: ``nominal`` if admissible, else the nearest admissible candidate."""
        st = self.stats
        st.checks += 1
        nominal = np.asarray(nominal, float)
        rs = self.params.reversal_speed
        ref = self._u_now
        if self.params.reversal_of_velocity and float(np.hypot(*ref)) < rs:
            ref = np.asarray(velocity, float)  # braked already: the reversal of what is still flown
        if rs and float(nominal @ ref) < 0.0 and min(float(np.hypot(*nominal)), float(np.hypot(*ref))) >= rs:
            nominal = np.zeros(2)
            st.reversals += 1
        obs = self.relevant(np.asarray(position, float), obstacles, v_max)
        # the nominal may count on evasive backups too (eight headings at full speed; one candidate,
        # so the wider search costs little), but none that reverses it: alternating between a
        # command and its reversal flips the yaw setpoint every decision, which the attitude loop
        # does not follow as the model does (measured: the velocity drifts off both commands)
        evasive = self._evasive
        speed = float(np.hypot(*nominal))
        if speed > 0.5:
            evasive = evasive[evasive @ (nominal / speed) >= 0.0]
        nb = self.backups_for(nominal[None], evasive * v_max)
        # hold and brake first (they nearly always decide it), the evasive backups only if both fail
        prof = self.margin_profile(position, velocity, nominal[None], obs, arena, r_uav, period, nb[:, :2])[0]
        per_backup = prof.min(axis=1)
        if per_backup.max() < 0.0 and nb.shape[1] > 2:
            prof = self.margin_profile(position, velocity, nominal[None], obs, arena, r_uav, period, nb)[0]
            per_backup = prof.min(axis=1)
        k = int(np.argmax(per_backup))
        m_nom = float(per_backup[k])
        if m_nom >= 0.0:
            decision = ShieldDecision(nominal.copy(), False, True, m_nom, m_nom)
            backup = nb[0, k]
        else:
            cands = self.candidates(nominal, v_max)
            # nearest first, in chunks: the first admissible one in this order is the nearest
            # admissible, so most overrides never roll out the far candidates
            cands = cands[np.argsort(np.hypot(*(cands - nominal).T), kind="stable")]
            bk = self.backups_for(cands)
            found = self.first_admissible(position, velocity, cands, obs, arena, r_uav, period, bk)
            evasive = found is None and self.params.evasive_backups
            if evasive:
                # no candidate can be held or braked from: let every one count on the evasive
                # backups too (eight headings at full speed), the nearest admissible again first
                bk = self.backups_for(cands, self.evasive_backups(v_max))
            likely_obs = None
            if found is None and self.params.likely_weight and obs.velocities is not None and obs.speeds.any():
                likely_obs = obs.likely()
            if (found is None and self.compiled and len(self.times) <= 128 and self.params.likely_weight >= 0.0
                    and not self.params.likely_keep):
                # compiled: the evasive search and the fallback's scores in one pass over the pairs,
                # cutting short those that cannot win (the same answer; a likely weight < 0 would
                # void the bound that cuts them)
                found, unsafe = self._unsafe_compiled(position, velocity, cands, bk, obs, likely_obs, arena, r_uav,
                                                      period, search=evasive)
            elif found is None:
                prof = self.margin_profile(position, velocity, cands, obs, arena, r_uav, period, bk)  # (C, B, T)
                if evasive:
                    found = self.first_of(prof.min(axis=2))
                if found is None:
                    likely = None if likely_obs is None else self.margin_profile(
                        position, velocity, cands, likely_obs, arena, r_uav, period, bk, buffers=False)
                    j, b = self.least_unsafe(cands, prof, likely, velocity)
                    unsafe = j, b, float(prof[j].min(axis=1).max())
            if found is not None:
                if evasive:
                    st.evasive += 1
                j, mj, bj = found
                decision = ShieldDecision(cands[j].copy(), True, True, mj, m_nom)
                backup = bk[j, bj]
            else:
                j, b, mj = unsafe
                st.likely += likely_obs is not None
                st.unsafe += 1
                decision = ShieldDecision(cands[j].copy(), True, False, mj, m_nom)
                backup = bk[j, b]
            st.overrides += 1
        self._u_now = decision.command.copy()
        self._backup = np.array(backup, float)
        self._unsafe_before = not decision.safe
        decision.backup = self._backup.copy()
        return decision


def oracle_obstacles(centres: np.ndarray, radii: np.ndarray, velocities: np.ndarray) -> Obstacles:
    """Ground truth as bounded-speed sets: each cylinder's speed is kept through reflections (and
    its velocity now is its likely motion)."""
    vel = np.asarray(velocities, float).reshape(-1, 2)
    return Obstacles(np.asarray(centres, float), np.asarray(radii, float), np.hypot(*vel.T), vel)


__all__ = ["Obstacles", "Shield", "ShieldDecision", "ShieldParams", "ShieldStats", "oracle_obstacles"]
