"""Sensing faults, as a real vehicle meets them: what the policy's observation and the safety filter
both read of the LiDAR, corrupted the same way (``UavNavEnv(range_noise=..., range_dropout=...,
sensing_latency=...)``; ``EnvConfig`` documents each option and its unit).

* **Range noise**: each return (a ray that hit something, range < r_cap) gets Gaussian noise of
  standard deviation ``range_noise`` m, the reading clipped to [0, r_cap]; a ray that saw nothing
  still reads r_cap.
* **Dropout**: each return is lost with probability ``range_dropout`` and reads r_cap (no echo).
* **Latency**: the scan delivered is the one measured ``sensing_latency`` sensing updates earlier
  (one update a decision, or one per filter call with ``filter_hz``), its ranges and ray azimuths
  as measured then. The policy's observation reads it at the position now (as an uncompensated
  late scan would be); the scan carries its timestamp and the position it was measured from
  (``Scan.time``, ``Scan.origin``, as a LiDAR driver stamps its scans), which the filter is handed
  (``FilterInput.scan_time``, ``scan_origin``) and a filter may use.

Noise and dropout are applied when a scan is measured, so a late scan carries its own noise. Every
draw comes from a generator the environment seeds with a child of the episode's seed sequence, so
the world's own draws (this episode's and the next ones') are those of a fault-free run; with every
option at zero nothing is drawn and the scan is the simulator's, bit for bit.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Scan:
    """One LiDAR scan as delivered: the forward fan (policy) and the ring (filter), ranges in m,
    world azimuths in rad."""

    fan: np.ndarray
    fan_azimuths: np.ndarray
    ring: np.ndarray
    ring_azimuths: np.ndarray
    time: float | None = None
    """when it was measured (the scan's timestamp), s of mission time (None: not recorded)"""
    origin: np.ndarray | None = None
    """where it was measured from, the UAV's (x, y), m (None: not recorded)"""


class SensorModel:
    """The faults of one environment: :meth:`reset` at every episode, :meth:`measure` at every sensing."""

    def __init__(self, range_noise: float, range_dropout: float, latency: int, r_cap: float) -> None:
        self.range_noise, self.range_dropout, self.latency, self.r_cap = range_noise, range_dropout, latency, r_cap
        self.active = range_noise > 0.0 or range_dropout > 0.0 or latency > 0
        """Whether any fault is on (with none, :meth:`measure` hands the scan through untouched)."""
        self._rng = np.random.default_rng(0)
        self._queue: deque[Scan] = deque(maxlen=latency + 1)
        self.delivered: Scan | None = None
        """The scan :meth:`measure` delivered last (None before the first of an episode)."""

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._queue.clear()
        self.delivered = None

    def _corrupt(self, ranges: np.ndarray) -> np.ndarray:
        out = np.array(ranges, dtype=np.float64)
        if self.range_noise > 0.0:
            echo = out < self.r_cap
            noisy = np.clip(out + self._rng.normal(0.0, self.range_noise, out.shape), 0.0, self.r_cap)
            out = np.where(echo, noisy, out)
        if self.range_dropout > 0.0:
            out[self._rng.random(out.shape) < self.range_dropout] = self.r_cap
        return out

    def measure(self, scan: Scan) -> Scan:
        """The scan delivered now, given the one measured now."""
        if not self.active:
            self.delivered = scan
            return scan
        measured = Scan(self._corrupt(scan.fan), scan.fan_azimuths, self._corrupt(scan.ring), scan.ring_azimuths,
                        scan.time, scan.origin)
        if not self._queue:  # the first scan of an episode stands in for the ones before it
            self._queue.extend([measured] * self.latency)
        self._queue.append(measured)
        self.delivered = self._queue[0]
        return self.delivered


__all__ = ["Scan", "SensorModel"]
