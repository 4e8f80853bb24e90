"""The benchmark protocol, versioned and held as data: what a result of ``uavnav-bench v1`` means.

A protocol fixes the worlds, the test seeds, the decision rate, the stress conditions, the metrics
and what a submission is. A change to any of them is a new version; results of different versions
are never put in one table (:mod:`uavnav_mj.eval.cards` refuses to). ``python -m uavnav_mj.eval
--protocol v1 [--full] --card CARD.json`` runs it for one submission.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any


@dataclass(frozen=True)
class Protocol:
    """One version of the protocol (all fields are part of it)."""

    version: str
    worlds: tuple[str, ...]
    """The test worlds (``uavnav_mj/<world>-v0``)."""
    seed: int
    """Episode ``i`` of every world and condition uses seed ``seed + i`` (the benchmark's table seeds)."""
    quick_episodes: int
    """Seeds per world and condition of a quick run."""
    full_episodes: int
    """Seeds per world and condition of a full run."""
    decision_hz: float
    """The rate at which a submission's filter runs, and its policy is queried unless it names one of
    ``policy_rates``, Hz."""
    v_max: float
    """The UAV's top speed, m/s: the straight-line bound of an episode is its start distance / v_max."""
    policy_rates: tuple[float, ...] = (10.0,)
    """The rates at which a submission's policy may be queried, Hz (a policy trained at 1 Hz is
    tested as trained; its filter, if any, still runs at ``decision_hz``)."""
    conditions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    """Condition name -> the environment options it sets (``uavnav_mj.eval.episodes.CONDITIONS``);
    ``nominal`` sets none."""
    metrics: tuple[str, ...] = ()
    """The metrics of each (world, condition), as the card's schema names them."""
    timing: tuple[str, ...] = ()
    """Measurements of the machine (the filter's latency): reported, never compared across machines."""
    submission: str = ""
    """What may be submitted."""
    bootstrap_resamples: int = 10_000
    bootstrap_seed: int = 0

    def episodes(self, full: bool) -> int:
        return self.full_episodes if full else self.quick_episodes

    def seeds(self, full: bool) -> range:
        return range(self.seed, self.seed + self.episodes(full))

    def as_dict(self) -> dict[str, Any]:
        return {"version": self.version, "worlds": list(self.worlds), "seed": self.seed,
                "quick_episodes": self.quick_episodes, "full_episodes": self.full_episodes,
                "decision_hz": self.decision_hz, "policy_rates": list(self.policy_rates),
                "v_max": self.v_max,
                "conditions": {k: dict(v) for k, v in self.conditions.items()}, "metrics": list(self.metrics),
                "timing": list(self.timing), "submission": self.submission}


V1 = Protocol(
    version="uavnav-bench v1",
    worlds=("DenseStatic", "DenseDynamic"),
    seed=1000,
    quick_episodes=100,
    full_episodes=1000,
    decision_hz=10.0,
    policy_rates=(1.0, 10.0),
    v_max=5.0,
    conditions=MappingProxyType({
        "nominal": MappingProxyType({}),
        "range-noise-0.05": MappingProxyType({"range_noise": 0.05}),
        "dropout-0.1": MappingProxyType({"range_dropout": 0.1}),
        "latency-1": MappingProxyType({"sensing_latency": 1}),
        "cylinders-3mps": MappingProxyType({"obstacle_speed_max": 3.0}),
    }),
    metrics=("success", "collision", "timeout", "out_of_bounds", "errors", "mission_time_s", "time_over_bound",
             "min_clearance_m", "intervention_mean"),
    timing=("filter_us_p50", "filter_us_p99"),
    submission="a policy (a shipped policy's name or folder, a Stable-Baselines3 TD3 / SAC .zip, or a Python "
               "callable module:attribute, obs -> action), optionally with a filter factory module:factory "
               "(factory() -> VelocityFilter); or a registered method by name",
)
"""Version 1: the dense worlds at the benchmark's seeds 1000-1099 (quick) or 1000-1999 (full), the
submission's filter at 10 Hz and its policy at 10 Hz or 1 Hz, nominal sensing and the four stress
conditions of the safety curves (range noise 0.05 m, dropout 0.1, one update of latency, cylinders
up to 3 m/s). Rates carry Wilson
intervals (3/n at zero); mission time (successes) and time over the straight-line bound carry
percentile-bootstrap intervals of the mean."""

PROTOCOLS: dict[str, Protocol] = {"v1": V1}
"""Every protocol this code knows, by short name."""


def protocol(name: str) -> Protocol:
    """The protocol called ``name`` (``"v1"`` or its full version string); ``ValueError`` naming the known ones."""
    for short, p in PROTOCOLS.items():
        if name in (short, p.version):
            return p
    raise ValueError(f"protocol {name!r} is not known to this code (known: "
                     f"{', '.join(f'{k} ({p.version})' for k, p in PROTOCOLS.items())})")


__all__ = ["PROTOCOLS", "V1", "Protocol", "protocol"]
