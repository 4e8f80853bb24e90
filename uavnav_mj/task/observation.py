"""The observations as pure functions, and their true bounds: the paper's (SPEC section 2, the
default), a metric variant (``EnvConfig(observation="metric")``) that means the same thing in
an arena of any size, and an egocentric one (``"ego"``) that also means the same at any heading.

The paper's, ``observation``:

| index | entry | bounds |
|---|---|---|
| 0, 1 | x / w, y / h (UAV) | [-0.05, 1.05] (the episode ends as soon as the UAV leaves the arena) |
| 2 | (yaw mod 2 pi) / pi | [0, 2] |
| 3 | measured horizontal speed / v_max | [0, 1.5] (clipped; the controller stays below ~1.1) |
| 4, 5 | x_T / w, y_T / h | [0, 1] |
| 6-14 | forward fan ranges d_i / r_cap, rays at -60 ... +60 deg | [0, 1] |
| 15 | beta / pi, beta = atan2(y_T - y, x_T - x) | [-1, 1] |
| 16 | d_t / sqrt(w^2 + h^2) | [0, 1.05] |
| 17 | alpha / pi, alpha = arccos(heading . (p_T - p) / d_t), unsigned | [0, 1] |

The metric variant, ``metric_observation``: the paper's divides positions by the arena's size and
the target distance by its diagonal, so the same obstacle situation reads differently in the
1000 x 1000 m training world and a 100 x 100 m test world. Here every length is in metres over
``r_cap`` and clipped there, and the absolute positions give way to the distances to the walls:

| index | entry | bounds |
|---|---|---|
| 0-3 | distances to the east, north, west and south walls / r_cap, clipped at 1 | [0, 1] |
| 4 | (yaw mod 2 pi) / pi | [0, 2] |
| 5 | measured horizontal speed / v_max | [0, 1.5] |
| 6-14 | forward fan ranges d_i / r_cap (as the paper's) | [0, 1] |
| 15 | beta / pi | [-1, 1] |
| 16 | min(d_t, r_cap) / r_cap | [0, 1] |
| 17 | alpha / pi | [0, 1] |

The egocentric variant, ``ego_observation`` (``EnvConfig(observation="ego")``): the metric
variant still reads the heading, the target's bearing and the walls in the world frame, so that
the same situation, turned, reads differently, and the heading's entry jumps from 2 to 0 facing
east and the bearing's from 1 to -1 with the target due west. Here nothing is in the world frame:
the situation turned about the UAV gives the same observation.

| index | entry | bounds |
|---|---|---|
| 0-3 | the boundary's distance along the body's forward, left, back and right axes / r_cap, clipped | [0, 1] |
| 4 | sin(beta - yaw): the target's bearing relative to the heading, left positive | [-1, 1] |
| 5 | measured horizontal speed / v_max | [0, 1.5] |
| 6-14 | forward fan ranges d_i / r_cap (as the paper's) | [0, 1] |
| 15 | cos(beta - yaw) | [-1, 1] |
| 16 | min(d_t, r_cap) / r_cap | [0, 1] |
| 17 | alpha / pi | [0, 1] |

The motion variant, ``EnvConfig(observation="metric-motion")``: one scan shows a moving cylinder
as a static one. This variant appends what was seen ``MOTION_LOOKBACK`` = 1 s earlier (ten
decisions at 10 Hz, one at 1 Hz: the same meaning at both rates), in the current fan's directions,
and how far the UAV has flown since, so that the change a static world explains is a linear
function of the entries and what is left is the obstacles' own motion:

| index | entry | bounds |
|---|---|---|
| 0-17 | the metric observation | as above |
| 18-26 | the ring scan of 1 s ago, interpolated in angle at the current fan rays' world azimuths, / r_cap | [0, 1] |
| 27, 28 | the displacement since that scan in the current body frame (forward, left) / (v_max * 1 s) | [-1.5, 1.5] |

Younger than 1 s, an episode compares with its first scan (the displacement says how far it came).
"""

from __future__ import annotations

import math

import numpy as np

from uavnav_mj.core.config import FAN_ANGLES, MOTION_LOOKBACK, OBSERVATIONS

FAN = slice(6, 6 + len(FAN_ANGLES))
"""The fan ranges' entries, one per ray of ``config.FAN_ANGLES``."""
BETA, DISTANCE, ALPHA = FAN.stop, FAN.stop + 1, FAN.stop + 2
OBS_DIM = ALPHA + 1
OBS_LOW = np.array([-0.05, -0.05, 0.0, 0.0, 0.0, 0.0] + [0.0] * len(FAN_ANGLES) + [-1.0, 0.0, 0.0], dtype=np.float32)
OBS_HIGH = np.array([1.05, 1.05, 2.0, 1.5, 1.0, 1.0] + [1.0] * len(FAN_ANGLES) + [1.0, 1.05, 1.0], dtype=np.float32)


def _clip(obs: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``np.clip(obs, low, high, out=obs)`` with the two ufuncs called directly (the same values;
    ``np.clip``'s Python wrapper costs ~4 us, a twentieth of a 10 Hz decision)."""
    return np.minimum(np.maximum(obs, low, out=obs), high, out=obs)


def target_geometry(x: float, y: float, yaw: float, xt: float, yt: float) -> tuple[float, float, float]:
    """(beta, d_t, alpha): bearing to the target (rad, world frame), distance (m), and the unsigned
    angle between the heading and the line to the target (rad, in [0, pi])."""
    dx, dy = xt - x, yt - y
    d_t = math.hypot(dx, dy)
    beta = math.atan2(dy, dx)
    if d_t < 1e-9:
        return beta, d_t, 0.0
    cos_a = (dx * math.cos(yaw) + dy * math.sin(yaw)) / d_t
    return beta, d_t, math.acos(max(-1.0, min(1.0, cos_a)))


def observation(x: float, y: float, yaw: float, speed: float, xt: float, yt: float, fan: np.ndarray,
                width: float, height: float, v_max: float, r_cap: float,
                geometry: tuple[float, float, float] | None = None) -> np.ndarray:
    """Build the observation (float32, a fresh array) from measured state; ``fan`` in m.
    ``geometry``: ``target_geometry(x, y, yaw, xt, yt)`` when the caller has it already."""
    beta, d_t, alpha = geometry if geometry is not None else target_geometry(x, y, yaw, xt, yt)
    obs = np.empty(OBS_DIM, dtype=np.float32)
    obs[0] = x / width
    obs[1] = y / height
    obs[2] = yaw % (2 * math.pi) / math.pi
    obs[3] = speed / v_max
    obs[4] = xt / width
    obs[5] = yt / height
    obs[FAN] = np.asarray(fan) / r_cap
    obs[BETA] = beta / math.pi
    obs[DISTANCE] = d_t / math.hypot(width, height)
    obs[ALPHA] = alpha / math.pi
    return _clip(obs, OBS_LOW, OBS_HIGH)


METRIC_LOW = np.array([0.0] * 4 + [0.0, 0.0] + [0.0] * len(FAN_ANGLES) + [-1.0, 0.0, 0.0], dtype=np.float32)
METRIC_HIGH = np.array([1.0] * 4 + [2.0, 1.5] + [1.0] * len(FAN_ANGLES) + [1.0, 1.0, 1.0], dtype=np.float32)


def metric_observation(x: float, y: float, yaw: float, speed: float, fan: np.ndarray, width: float, height: float,
                       v_max: float, r_cap: float, geometry: tuple[float, float, float]) -> np.ndarray:
    """The metric variant (float32, a fresh array); ``geometry`` is ``target_geometry(...)``."""
    beta, d_t, alpha = geometry
    obs = np.empty(OBS_DIM, dtype=np.float32)
    obs[0] = (width - x) / r_cap
    obs[1] = (height - y) / r_cap
    obs[2] = x / r_cap
    obs[3] = y / r_cap
    obs[4] = yaw % (2 * math.pi) / math.pi
    obs[5] = speed / v_max
    obs[FAN] = np.asarray(fan) / r_cap
    obs[BETA] = beta / math.pi
    obs[DISTANCE] = d_t / r_cap
    obs[ALPHA] = alpha / math.pi
    return _clip(obs, METRIC_LOW, METRIC_HIGH)


EGO_AXES = (0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi)
"""The body-frame directions (rad from the heading, left positive) of the ego variant's boundary distances."""
EGO_LOW = np.array([0.0] * 4 + [-1.0, 0.0] + [0.0] * len(FAN_ANGLES) + [-1.0, 0.0, 0.0], dtype=np.float32)
EGO_HIGH = np.array([1.0] * 4 + [1.0, 1.5] + [1.0] * len(FAN_ANGLES) + [1.0, 1.0, 1.0], dtype=np.float32)


def boundary_distance(x: float, y: float, azimuth: float, width: float, height: float) -> float:
    """How far (m) the ray from (x, y) along the world ``azimuth`` (rad) runs before it leaves the
    arena [0, width] x [0, height]; 0 from a point on or outside the boundary."""
    if not (0.0 < x < width and 0.0 < y < height):
        return 0.0
    c, s = math.cos(azimuth), math.sin(azimuth)
    d = math.inf
    if c > 1e-12:
        d = (width - x) / c
    elif c < -1e-12:
        d = -x / c
    if s > 1e-12:
        d = min(d, (height - y) / s)
    elif s < -1e-12:
        d = min(d, -y / s)
    return d


def ego_observation(x: float, y: float, yaw: float, speed: float, fan: np.ndarray, width: float, height: float,
                    v_max: float, r_cap: float, geometry: tuple[float, float, float]) -> np.ndarray:
    """The egocentric variant (float32, a fresh array); ``geometry`` is ``target_geometry(...)``."""
    beta, d_t, alpha = geometry
    relative = beta - yaw
    obs = np.empty(OBS_DIM, dtype=np.float32)
    for i, axis in enumerate(EGO_AXES):
        obs[i] = boundary_distance(x, y, yaw + axis, width, height) / r_cap
    obs[4] = math.sin(relative)
    obs[5] = speed / v_max
    obs[FAN] = np.asarray(fan) / r_cap
    obs[BETA] = math.cos(relative)
    obs[DISTANCE] = d_t / r_cap
    obs[ALPHA] = alpha / math.pi
    return _clip(obs, EGO_LOW, EGO_HIGH)


PAST_FAN = slice(OBS_DIM, OBS_DIM + len(FAN_ANGLES))
"""The motion variant's past scan entries, one per fan ray."""
DISPLACEMENT = slice(PAST_FAN.stop, PAST_FAN.stop + 2)
MOTION_DIM = DISPLACEMENT.stop
MOTION_LOW = np.concatenate([METRIC_LOW, np.zeros(len(FAN_ANGLES)), [-1.5, -1.5]]).astype(np.float32)
MOTION_HIGH = np.concatenate([METRIC_HIGH, np.ones(len(FAN_ANGLES)), [1.5, 1.5]]).astype(np.float32)


def resample_scan(ranges: np.ndarray, azimuths: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """A scan of ``ranges`` (k,) taken along the world ``azimuths`` (k,, rad), linearly interpolated
    in angle (periodic in 2 pi) at the world azimuths ``directions`` (m,, rad)."""
    tau = 2.0 * math.pi
    return np.interp(np.mod(directions, tau), np.mod(azimuths, tau), ranges, period=tau)


def motion_entries(past_ranges: np.ndarray, past_azimuths: np.ndarray, fan_azimuths: np.ndarray,
                   displacement: tuple[float, float], yaw: float, v_max: float, r_cap: float) -> np.ndarray:
    """The motion variant's entries 18-28 (float64, unclipped): the past ring scan read along the
    current fan rays, / r_cap, and the world ``displacement`` (dx, dy, m) since it in the body frame
    of ``yaw``, / (v_max ``MOTION_LOOKBACK``)."""
    past = resample_scan(past_ranges, past_azimuths, fan_azimuths) / r_cap
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = displacement
    scale = v_max * MOTION_LOOKBACK
    return np.concatenate([past, [(c * dx + s * dy) / scale, (c * dy - s * dx) / scale]])


def observe(variant: str, x: float, y: float, yaw: float, speed: float, xt: float, yt: float, fan: np.ndarray,
            width: float, height: float, v_max: float, r_cap: float,
            geometry: tuple[float, float, float], motion: np.ndarray | None = None) -> np.ndarray:
    """The observation of ``variant`` (one of ``OBSERVATIONS``); ``geometry`` is
    ``target_geometry(...)``; ``motion``: ``motion_entries(...)``, which "metric-motion" needs."""
    if variant == "paper":
        return observation(x, y, yaw, speed, xt, yt, fan, width, height, v_max, r_cap, geometry)
    if variant == "ego":
        return ego_observation(x, y, yaw, speed, fan, width, height, v_max, r_cap, geometry)
    obs = metric_observation(x, y, yaw, speed, fan, width, height, v_max, r_cap, geometry)
    if variant == "metric":
        return obs
    if motion is None or np.shape(motion) != (MOTION_DIM - OBS_DIM,):
        raise ValueError(f"observation={variant!r} needs motion entries of shape ({MOTION_DIM - OBS_DIM},), got "
                         f"{None if motion is None else np.shape(motion)}")
    return _clip(np.concatenate([obs, np.asarray(motion, dtype=np.float32)]), MOTION_LOW, MOTION_HIGH)


def turned(variant: str, obs: np.ndarray, quarter_turns: int) -> np.ndarray:
    """The observation of the same situation turned counter-clockwise by ``quarter_turns`` x 90 deg
    about the UAV, the arena's walls with it (a fresh array). The ego variant reads the same; the
    metric ones move their wall distances round and add the turn to the heading and the bearing. The
    paper's divides positions by the arena's width and height, which a turn swaps: it raises."""
    out = np.array(obs, dtype=np.float32)
    if variant == "ego":
        return out
    if variant not in ("metric", "metric-motion"):
        raise ValueError(f"turned: observation={variant!r}; expected 'metric', 'metric-motion' or 'ego'")
    k = int(quarter_turns) % 4
    out[:4] = np.roll(out[:4], k)  # (east, north, west, south): a turn by 90 deg puts east's distance to the north
    yaw = (float(out[4]) * math.pi + k * 0.5 * math.pi) % (2 * math.pi)
    beta = float(out[BETA]) * math.pi + k * 0.5 * math.pi
    out[4] = yaw / math.pi
    out[BETA] = math.atan2(math.sin(beta), math.cos(beta)) / math.pi
    return out


def bounds(variant: str) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of an observation variant."""
    if variant == "paper":
        return OBS_LOW, OBS_HIGH
    if variant == "metric":
        return METRIC_LOW, METRIC_HIGH
    if variant == "metric-motion":
        return MOTION_LOW, MOTION_HIGH
    if variant == "ego":
        return EGO_LOW, EGO_HIGH
    raise ValueError(f"observation={variant!r} must be one of {OBSERVATIONS}")


def obs_dim(variant: str) -> int:
    """The observation size of a variant (18, or 29 for "metric-motion")."""
    return len(bounds(variant)[0])
