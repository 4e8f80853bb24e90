"""The shield's margin profile compiled with numba: one call per decision instead of NumPy's
(C, B, T, N) temporaries.

:meth:`uavnav_mj.safety.shield.Shield.margin_profile` rolls every (candidate, backup) pair forward on
the identified vehicle model (:meth:`uavnav_mj.safety.vehicle.VehicleModel.rollout_switch`, in closed
form) and takes, at each time of the horizon, the worst margin against the walls and every
obstacle's bounded-speed disc. :func:`margin_profile` here does the same operations in the same
order, one pair and one instant at a time, so nothing of size (C, B, T, N) is ever stored.
``tests/test_shield.py`` checks it against the NumPy reference on random states and whole
episodes (equal to a few ulps: NumPy's vectorised ``exp`` and libm's may differ in the last bit).

:func:`least_unsafe` is the unsafe decision's pass: the evasive search, then the fallback's scores,
from the same rollouts, with the pairs that cannot win cut short; its finished scores are
:func:`unsafe_scores`' of :func:`margin_profile`, to the bit.

Without numba, or with ``UAVNAV_MJ_COMPILED=0`` in the environment, ``AVAILABLE`` is false and the
shield uses the NumPy reference.
"""

from __future__ import annotations

import math

import numpy as np

from uavnav_mj.core import jit

AVAILABLE, REASON = jit.AVAILABLE, jit.REASON  # else the NumPy reference serves
if AVAILABLE:
    from numba import njit


def _segment(vx, vy, ux, uy, k, a):
    """What holding command ``u`` from velocity ``v`` keeps constant (``VehicleModel.hold``): the
    error's initial norm ``g0``, its direction, the end ``t1`` of the saturated phase and the norm
    ``g1`` there."""
    ex = ux - vx
    ey = uy - vy
    g0 = math.hypot(ex, ey)
    norm = max(g0, 1e-12)
    t1 = max(0.0, (g0 - a / k) / a)
    return g0, ex / norm, ey / norm, t1, min(g0, a / k)


def _at(px, py, ux, uy, g0, unit_x, unit_y, t1, g1, t, k, a):
    """Position and velocity ``t`` s into a segment (``VehicleModel._norm_profile``'s arithmetic)."""
    if t <= t1:
        g = g0 - a * t
        g_int = g0 * t - 0.5 * a * t * t
    else:
        decay = math.exp(-k * max(t - t1, 0.0))
        g = g1 * decay
        g_int = g0 * t1 - 0.5 * a * t1 * t1 + g1 * (1.0 - decay) / k
    return px + ux * t - unit_x * g_int, py + uy * t - unit_y * g_int, ux - unit_x * g, uy - unit_y * g


def _margin(px, py, ux, uy, s0, pdx, pdy, cx, cy, s1, p1x, p1y, bx, by, s2, switch, t, rate, k, d, a, w, h, wall,
            centres, need0, speeds, velocities):
    """The worst-case margin at time ``t`` of the pair whose segments are ``s0`` (the command being
    flown, until the delay ``d``), ``s1`` (the candidate, for ``switch`` s) and ``s2`` (the backup).
    ``_margin_profile``'s inner arithmetic, written again on purpose: called from there, numba's
    inlining made the profile 1.8 x slower (measured), and the two must agree to the bit
    (``tests/test_shield.py``)."""
    if t <= d:
        x, y, _, _ = _at(px, py, ux, uy, s0[0], s0[1], s0[2], s0[3], s0[4], t, k, a)
    elif t <= d + switch:
        x, y, _, _ = _at(pdx, pdy, cx, cy, s1[0], s1[1], s1[2], s1[3], s1[4], t - d, k, a)
    else:
        x, y, _, _ = _at(p1x, p1y, bx, by, s2[0], s2[1], s2[2], s2[3], s2[4], max(t - d - switch, 0.0), k, a)
    err = rate * t
    worst = min(min(x, w - x), min(y, h - y)) - wall - err
    n_o = len(need0)
    if n_o:
        least = math.inf
        for j in range(n_o):
            dx = x - (centres[j, 0] + velocities[j, 0] * t)
            dy = y - (centres[j, 1] + velocities[j, 1] * t)
            gap = math.sqrt(dx * dx + dy * dy) - (need0[j] + speeds[j] * t)
            if gap < least:
                least = gap
        worst = min(worst, least - err)
    return worst


def _margin_profile(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds,
                    velocities, out):
    """Fills ``out`` (C, B, T) with the worst-case margin of candidate c flown for ``switch`` s and
    then backup (c, b), at each time of ``times``. ``model`` is (k, delay, accel_max, error_rate,
    error_per_change); ``arena`` (width, height, wall_clearance); ``need0`` is each obstacle's
    ``radius + r_uav + clearance``, moving on at ``velocities`` (N, 2) while its disc grows at
    ``speeds``."""
    k, d, a, e_rate, e_change = model[0], model[1], model[2], model[3], model[4]
    w, h, wall = arena[0], arena[1], arena[2]
    px, py, vx, vy = p0[0], p0[1], v0[0], v0[1]
    ux, uy = u_now[0], u_now[1]
    s0 = _segment(vx, vy, ux, uy, k, a)
    pdx, pdy, vdx, vdy = _at(px, py, ux, uy, s0[0], s0[1], s0[2], s0[3], s0[4], d, k, a)  # the delay's end
    n_c, n_b, n_t = out.shape
    n_o = len(need0)
    for c in range(n_c):
        cx, cy = cands[c, 0], cands[c, 1]
        s1 = _segment(vdx, vdy, cx, cy, k, a)
        p1x, p1y, v1x, v1y = _at(pdx, pdy, cx, cy, s1[0], s1[1], s1[2], s1[3], s1[4], switch, k, a)  # the switch
        change_c = math.hypot(cx - vx, cy - vy)
        for b in range(n_b):
            bx, by = backups[c, b, 0], backups[c, b, 1]
            s2 = _segment(v1x, v1y, bx, by, k, a)
            change = max(change_c, math.hypot(bx - vx, by - vy))
            rate = e_rate + e_change * change
            for i in range(n_t):
                t = times[i]
                if t <= d:
                    x, y, _, _ = _at(px, py, ux, uy, s0[0], s0[1], s0[2], s0[3], s0[4], t, k, a)
                elif t <= d + switch:
                    x, y, _, _ = _at(pdx, pdy, cx, cy, s1[0], s1[1], s1[2], s1[3], s1[4], t - d, k, a)
                else:
                    x, y, _, _ = _at(p1x, p1y, bx, by, s2[0], s2[1], s2[2], s2[3], s2[4],
                                     max(t - d - switch, 0.0), k, a)
                err = rate * t
                worst = min(min(x, w - x), min(y, h - y)) - wall - err
                if n_o:
                    least = math.inf
                    for j in range(n_o):
                        dx = x - (centres[j, 0] + velocities[j, 0] * t)
                        dy = y - (centres[j, 1] + velocities[j, 1] * t)
                        gap = math.sqrt(dx * dx + dy * dy) - (need0[j] + speeds[j] * t)
                        if gap < least:
                            least = gap
                    worst = min(worst, least - err)
                out[c, b, i] = worst


def _first(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds, velocities):
    """The first candidate (in order) whose best backup keeps a margin >= 0 over the whole horizon:
    (c, its margin, that backup), (-1, -inf, -1) if none; the arguments as in ``_margin_profile``.
    A pair is abandoned at the first instant that decides it: its margin so far below 0, or (once a
    backup of the candidate is admissible) no larger than the best backup's. The margins are
    ``_margin_profile``'s numbers (``_margin`` does its arithmetic)."""
    k, d, a, e_rate, e_change = model[0], model[1], model[2], model[3], model[4]
    w, h, wall = arena[0], arena[1], arena[2]
    px, py, vx, vy = p0[0], p0[1], v0[0], v0[1]
    ux, uy = u_now[0], u_now[1]
    s0 = _segment(vx, vy, ux, uy, k, a)
    pdx, pdy, vdx, vdy = _at(px, py, ux, uy, s0[0], s0[1], s0[2], s0[3], s0[4], d, k, a)  # the delay's end
    n_c, n_b, n_t = len(cands), backups.shape[1], len(times)
    for c in range(n_c):
        cx, cy = cands[c, 0], cands[c, 1]
        s1 = _segment(vdx, vdy, cx, cy, k, a)
        p1x, p1y, v1x, v1y = _at(pdx, pdy, cx, cy, s1[0], s1[1], s1[2], s1[3], s1[4], switch, k, a)  # the switch
        change_c = math.hypot(cx - vx, cy - vy)
        best, best_b = -math.inf, -1
        for b in range(n_b):
            bx, by = backups[c, b, 0], backups[c, b, 1]
            s2 = _segment(v1x, v1y, bx, by, k, a)
            change = max(change_c, math.hypot(bx - vx, by - vy))
            rate = e_rate + e_change * change
            running = math.inf
            for i in range(n_t):
                m = _margin(px, py, ux, uy, s0, pdx, pdy, cx, cy, s1, p1x, p1y, bx, by, s2, switch, times[i], rate,
                            k, d, a, w, h, wall, centres, need0, speeds, velocities)
                running = min(running, m)
                if running < 0.0 or (best_b >= 0 and running <= best):
                    break
            if running >= 0.0 and (best_b < 0 or running > best):
                best, best_b = running, b
        if best_b >= 0:
            return c, best, best_b
    return -1, -math.inf, -1


def _horizon_sum(row, weight):
    """sum over the horizon of min(row, 0) * weight, summed as NumPy sums a row of at most 128
    entries (eight running sums from 8 on; ``Shield`` uses NumPy for a longer horizon). The eight
    sums are scalars: an array of them, allocated per pair, cost a third of the fallback's scores."""
    n = len(row)
    if n < 8:
        res = 0.0
        for i in range(n):
            res += min(row[i], 0.0) * weight[i]
        return res
    r0 = min(row[0], 0.0) * weight[0]
    r1 = min(row[1], 0.0) * weight[1]
    r2 = min(row[2], 0.0) * weight[2]
    r3 = min(row[3], 0.0) * weight[3]
    r4 = min(row[4], 0.0) * weight[4]
    r5 = min(row[5], 0.0) * weight[5]
    r6 = min(row[6], 0.0) * weight[6]
    r7 = min(row[7], 0.0) * weight[7]
    i = 8
    while i < n - (n % 8):
        r0 += min(row[i], 0.0) * weight[i]
        r1 += min(row[i + 1], 0.0) * weight[i + 1]
        r2 += min(row[i + 2], 0.0) * weight[i + 2]
        r3 += min(row[i + 3], 0.0) * weight[i + 3]
        r4 += min(row[i + 4], 0.0) * weight[i + 4]
        r5 += min(row[i + 5], 0.0) * weight[i + 5]
        r6 += min(row[i + 6], 0.0) * weight[i + 6]
        r7 += min(row[i + 7], 0.0) * weight[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += min(row[i], 0.0) * weight[i]
        i += 1
    return res


def _scores(prof, likely, weight, likely_weight, likely_buffer, out):
    """``Shield.least_unsafe``'s score (C, B) into ``out``: the discounted violation over the horizon
    plus 1e-3 times the worst margin; with ``likely`` (C, B, T; empty: none), only the pairs that miss
    the likely motion (by ``likely_buffer`` or more) where any does, else ``likely_weight`` times its
    discounted violation added."""
    n_c, n_b, n_t = prof.shape
    any_clear = False
    for c in range(n_c):
        for b in range(n_b):
            worst = math.inf
            for i in range(n_t):
                worst = min(worst, prof[c, b, i])
            out[c, b] = _horizon_sum(prof[c, b], weight) + 1e-3 * worst
            if likely.shape[0]:
                clear = True
                for i in range(n_t):
                    if likely[c, b, i] < likely_buffer:
                        clear = False
                        break
                any_clear = any_clear or clear
    if likely.shape[0] and likely_weight != 0.0:
        for c in range(n_c):
            for b in range(n_b):
                if any_clear:
                    clear = True
                    for i in range(n_t):
                        if likely[c, b, i] < likely_buffer:
                            clear = False
                            break
                    if not clear:
                        out[c, b] = -math.inf
                else:
                    out[c, b] = out[c, b] + likely_weight * _horizon_sum(likely[c, b], weight)


def _nearest(x, y, t, centres, velocities, need0, speeds):
    """The least gap at time ``t`` from (x, y) to the obstacles' discs (centres moving on at
    ``velocities``, radii ``need0`` growing at ``speeds``): ``_margin_profile``'s obstacle loop."""
    least = math.inf
    for j in range(len(need0)):
        dx = x - (centres[j, 0] + velocities[j, 0] * t)
        dy = y - (centres[j, 1] + velocities[j, 1] * t)
        gap = math.sqrt(dx * dx + dy * dy) - (need0[j] + speeds[j] * t)
        if gap < least:
            least = gap
    return least


def _least_unsafe(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds, velocities,
                  l_model, l_arena, l_need0, l_speeds, l_velocities, use_likely, weight, likely_weight, compete,
                  exact, search, likely_buffer, score, found):
    """The evasive search and then ``Shield.least_unsafe``'s scores, straight from the rollouts: the
    set margins (the arguments as in ``_margin_profile``) and, with ``use_likely``, the likely
    motion's (``l_*``: no buffers, no growth) from the same positions, with no (C, B, T) array.

    With ``search``, the first candidate (in order) with a pair admissible over the whole horizon
    is the answer, as ``Shield.first_of`` picks it from the full profile: ``found`` gets (its index,
    its best pair's margin, that backup) and the scores are not finished. Otherwise (or with no such
    candidate) ``score`` (C, B) gets the scores of the pairs that can win, to the bit of
    ``_scores``' numbers, and -inf for the others: the score only falls along the horizon (every
    term is a violation, <= 0), so a pair is abandoned once it has violated the sets (so it is not
    admissible) and its partial score is below the best finished one it competes with (less a
    1e-9 relative margin for the order of the sums). Candidates not in ``compete`` (reversals) are
    followed only as long as they could be admissible or still miss the likely motion (which
    decides for every pair whether that counts); those in ``exact`` (the command being flown, which
    ``commit`` compares) are always finished. The rollout's three segments are
    ``_margin_profile``'s lines, written again on purpose, as in ``_margin``: the two must agree
    to the bit, and a shared helper with this many arguments compiled slower (measured there)."""
    k, d, a, e_rate, e_change = model[0], model[1], model[2], model[3], model[4]
    le_rate, le_change = l_model[3], l_model[4]
    w, h, wall = arena[0], arena[1], arena[2]
    l_wall = l_arena[2]
    px, py, vx, vy = p0[0], p0[1], v0[0], v0[1]
    ux, uy = u_now[0], u_now[1]
    s0 = _segment(vx, vy, ux, uy, k, a)
    pdx, pdy, vdx, vdy = _at(px, py, ux, uy, s0[0], s0[1], s0[2], s0[3], s0[4], d, k, a)  # the delay's end
    n_c, n_b, n_t = len(cands), backups.shape[1], len(times)
    n_o = len(need0)
    row = np.empty(n_t)
    lrow = np.empty(n_t)
    set_score = np.full((n_c, n_b), -math.inf)
    likely_sum = np.zeros((n_c, n_b))
    clear_pair = np.zeros((n_c, n_b), dtype=np.bool_)
    done = np.zeros((n_c, n_b), dtype=np.bool_)
    found[0], found[1], found[2] = -1.0, -math.inf, -1.0
    any_clear = False
    best0 = best1 = best2 = -math.inf  # the best finished competing score: no likely / clear pairs / all
    for c in range(n_c):
        comp, full = compete[c], exact[c]
        if not search and not comp and not full and (not use_likely or any_clear):
            continue  # neither its score nor its clearance is needed
        cx, cy = cands[c, 0], cands[c, 1]
        s1 = _segment(vdx, vdy, cx, cy, k, a)
        p1x, p1y, v1x, v1y = _at(pdx, pdy, cx, cy, s1[0], s1[1], s1[2], s1[3], s1[4], switch, k, a)  # the switch
        change_c = math.hypot(cx - vx, cy - vy)
        admissible, adm_m, adm_b = False, -math.inf, -1
        for b in range(n_b):
            bx, by = backups[c, b, 0], backups[c, b, 1]
            s2 = _segment(v1x, v1y, bx, by, k, a)
            change = max(change_c, math.hypot(bx - vx, by - vy))
            rate = e_rate + e_change * change
            l_rate = le_rate + le_change * change
            part, least_m, l_part, clear, cut = 0.0, math.inf, 0.0, True, False
            for i in range(n_t):
                t = times[i]
                if t <= d:
                    x, y, _, _ = _at(px, py, ux, uy, s0[0], s0[1], s0[2], s0[3], s0[4], t, k, a)
                elif t <= d + switch:
                    x, y, _, _ = _at(pdx, pdy, cx, cy, s1[0], s1[1], s1[2], s1[3], s1[4], t - d, k, a)
                else:
                    x, y, _, _ = _at(p1x, p1y, bx, by, s2[0], s2[1], s2[2], s2[3], s2[4],
                                     max(t - d - switch, 0.0), k, a)
                box = min(min(x, w - x), min(y, h - y))
                err = rate * t
                worst = box - wall - err
                if n_o:
                    worst = min(worst, _nearest(x, y, t, centres, velocities, need0, speeds) - err)
                row[i] = worst
                part += min(worst, 0.0) * weight[i]
                least_m = min(least_m, worst)
                if use_likely:
                    l_err = l_rate * t
                    l_worst = box - l_wall - l_err
                    if n_o:
                        l_worst = min(l_worst, _nearest(x, y, t, centres, l_velocities, l_need0, l_speeds) - l_err)
                    lrow[i] = l_worst
                    if l_worst < likely_buffer:
                        clear = False
                    l_part += min(l_worst, 0.0) * weight[i]
                if full or admissible or least_m >= 0.0:
                    continue  # finished: it may be admissible (or its candidate is already)
                if not comp:
                    if not use_likely or any_clear or not clear:
                        cut = True
                        break
                    continue
                bound = part + 1e-3 * least_m
                if not use_likely:
                    if bound < best0 - 1e-9 * (1.0 + abs(best0)):
                        cut = True
                        break
                elif clear:
                    if bound < best1 - 1e-9 * (1.0 + abs(best1)):  # best1 finite: some pair is clear
                        cut = True
                        break
                elif any_clear or bound + likely_weight * l_part < best2 - 1e-9 * (1.0 + abs(best2)):
                    cut = True
                    break
            if cut:
                continue
            if search and least_m >= 0.0:
                if not admissible or least_m > adm_m:
                    adm_m, adm_b = least_m, b
                admissible = True
            done[c, b] = True
            sc = _horizon_sum(row, weight) + 1e-3 * least_m
            set_score[c, b] = sc
            if use_likely:
                ls = _horizon_sum(lrow, weight)
                likely_sum[c, b] = ls
                clear_pair[c, b] = clear
                any_clear = any_clear or clear
                if comp:
                    if clear:
                        best1 = max(best1, sc)
                    best2 = max(best2, sc + likely_weight * ls)
            elif comp:
                best0 = max(best0, sc)
        if admissible:
            found[0], found[1], found[2] = float(c), adm_m, float(adm_b)
            return
    for c in range(n_c):
        for b in range(n_b):
            if not done[c, b] or not (compete[c] or exact[c]):
                score[c, b] = -math.inf
            elif not use_likely:
                score[c, b] = set_score[c, b]
            elif any_clear:
                score[c, b] = set_score[c, b] if clear_pair[c, b] else -math.inf
            else:
                score[c, b] = set_score[c, b] + likely_weight * likely_sum[c, b]


if AVAILABLE:
    _segment = njit(cache=True, nogil=True, inline="always")(_segment)
    _at = njit(cache=True, nogil=True, inline="always")(_at)
    _margin = njit(cache=True, nogil=True, inline="always")(_margin)
    _nearest = njit(cache=True, nogil=True, inline="always")(_nearest)
    _margin_profile = njit(cache=True, nogil=True)(_margin_profile)
    _horizon_sum = njit(cache=True, nogil=True)(_horizon_sum)
    _scores = njit(cache=True, nogil=True)(_scores)
    _first = njit(cache=True, nogil=True)(_first)
    _least_unsafe = njit(cache=True, nogil=True)(_least_unsafe)


def margin_profile(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds,
                   velocities) -> np.ndarray:
    """(C, B, T) worst-case margins; the arguments as in ``_margin_profile`` (float64 arrays)."""
    out = np.empty((len(cands), backups.shape[1], len(times)))
    _margin_profile(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds, velocities,
                    out)
    return out


def first_admissible(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds,
                     velocities) -> tuple[int, float, int]:
    """The first candidate (in order) with a backup that keeps a margin >= 0 over the horizon:
    (its index, the largest such margin, the first backup that has it), or (-1, -inf, -1); the
    arguments as in ``_margin_profile``. Equal to taking ``margin_profile(...).min(axis=2)``, its argmax over
    the backups and the first candidate >= 0, without the pairs that cannot change the answer."""
    c, m, b = _first(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds, velocities)
    return int(c), float(m), int(b)


def unsafe_scores(prof: np.ndarray, likely: np.ndarray | None, weight: np.ndarray, likely_weight: float,
                  likely_buffer: float = 0.0) -> np.ndarray:
    """``Shield.least_unsafe``'s scores (C, B) of the margin profiles (C, B, T), compiled: the same
    numbers as its NumPy expressions (each row's sum summed as NumPy does)."""
    out = np.empty(prof.shape[:2])
    _scores(np.ascontiguousarray(prof), np.zeros((0, 0, 0)) if likely is None else np.ascontiguousarray(likely),
            np.ascontiguousarray(weight, dtype=np.float64), float(likely_weight), float(likely_buffer), out)
    return out


def least_unsafe(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds, velocities,
                 likely: tuple | None, weight: np.ndarray, likely_weight: float, compete: np.ndarray,
                 exact: np.ndarray, search: bool,
                 likely_buffer: float = 0.0) -> tuple[tuple[int, float, int] | None, np.ndarray | None]:
    """The evasive search (with ``search``) and, if it finds nothing, ``Shield.least_unsafe``'s scores
    (C, B), from the rollouts, without the profiles (see ``_least_unsafe``): ((candidate, margin,
    backup), None) for the first candidate with an admissible pair, else (None, the scores: to the bit
    for the pairs that can win, -inf for the others). The first thirteen arguments as in
    ``_margin_profile``; ``likely``: (model, arena, need0, speeds, velocities) of the obstacles' likely
    motion, or None; ``compete`` (C,): the candidates that compete in the fallback; ``exact`` (C,):
    those whose scores are finished whatever they are."""
    n_c, n_b = len(cands), backups.shape[1]
    score = np.empty((n_c, n_b))
    found = np.empty(3)
    if likely is None:
        z2, z1 = np.zeros((0, 2)), np.zeros(0)
        likely, use = (model, arena, z1, z1, z2), False
    else:
        use = True
    _least_unsafe(p0, v0, u_now, cands, backups, switch, times, model, arena, centres, need0, speeds, velocities,
                  *likely, use, np.ascontiguousarray(weight, dtype=np.float64), float(likely_weight),
                  np.ascontiguousarray(compete, dtype=np.bool_), np.ascontiguousarray(exact, dtype=np.bool_),
                  bool(search), float(likely_buffer), score, found)
    if found[0] >= 0:
        return (int(found[0]), float(found[1]), int(found[2])), None
    return None, score


_WARM = [False]


def warm() -> None:
    """Compile (or load from numba's cache) before the first decision, so that no decision's
    timing carries it."""
    if AVAILABLE and not _WARM[0]:
        z2, z1 = np.zeros((1, 2)), np.ones(1)
        unsafe_scores(np.zeros((1, 1, 1)), np.zeros((1, 1, 1)), np.ones(1), 1.0)
        args = (np.zeros(2), np.zeros(2), np.zeros(2), z2, np.zeros((1, 1, 2)), 0.1, z1,
                np.array([3.0, 0.1, 4.0, 0.0, 0.0]), np.array([10.0, 10.0, 0.5]), z2, z1, z1, z2)
        for kernel in (margin_profile, first_admissible):
            kernel(*args)
        for likely in (None, (args[7], args[8], z1, z1, z2)):
            for search in (False, True):
                least_unsafe(*args, likely, z1, 1.0, np.ones(1, bool), np.ones(1, bool), search)
        _WARM[0] = True


__all__ = ["AVAILABLE", "REASON", "first_admissible", "least_unsafe", "margin_profile", "unsafe_scores", "warm"]
