"""Two versions of the shield taking turns on the same recorded decisions, in one process.

Flies ``--episodes`` tuning episodes of ``--method`` (default ``goal-cbf-tracked``) in ``--world``
and records every call of its shield (and every reset). It then replays the calls ``--passes``
times through this checkout's ``Shield`` and the ``Shield`` of another checkout
(``--other PATH/uavnav_mj/safety/shield.py``; it runs on this checkout's kernels). The two shields
alternate call by call, and the order flips at each pass. Both make the same decisions (check that
separately, e.g. with ``scripts/same_episodes.py``), so each keeps the state the episode had. It
prints p50 and p99 over all calls, and the mean over the decisions with no admissible command. The
machine's drift between runs cancels here, which a whole-filter A/B does not give.
``--other-kernels PATH/uavnav_mj/safety/shieldloop.py`` runs the other shield on that checkout's
compiled kernels instead, for an A/B of the kernels themselves.

    .venv/bin/python scripts/bench/bench_shield_replay.py --other /work/old/uavnav_mj/safety/shield.py \
        --world DenseStatic [--other-kernels /work/old/uavnav_mj/safety/shieldloop.py] [--episodes 10] \
        [--seed 5000] [--passes 3]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.safety.shield import Shield
from uavnav_mj.studies.tune import check_tuning_seeds


def load_module(name: str, path: Path):
    """The module at ``path``, loaded as ``name``."""
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ValueError(f"{path}: not a Python module")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def load_shield_class(path: Path, kernels: Path | None = None) -> type:
    """``Shield`` of the module at ``path`` (another checkout's ``uavnav_mj/safety/shield.py``), on
    this checkout's compiled kernels or on those of the module at ``kernels`` (its ``shieldloop.py``)."""
    module = load_module("other_shield", path)
    if kernels is not None:
        loop = load_module("other_shieldloop", kernels)
        if not hasattr(loop, "least_unsafe"):
            raise ValueError(f"--other-kernels {kernels}: not a shieldloop module (it has no least_unsafe)")
        loop.warm()
        module.shieldloop = loop
    return module.Shield


class Recorder:
    """The shield as the filter sees it, recording each call (None marks a reset)."""

    def __init__(self, shield: Shield) -> None:
        self.shield, self.calls = shield, []

    def __getattr__(self, name):
        return getattr(self.shield, name)

    def reset(self, velocity=None):
        self.calls.append(None)
        return self.shield.reset(velocity)

    def __call__(self, *args, **kwargs):
        self.calls.append((args, kwargs))
        return self.shield(*args, **kwargs)


def record(world: str, method_name: str, seed: int, episodes: int) -> tuple[list, Shield]:
    """(the shield's calls over the episodes, the shield)."""
    env = make_env(world, method_name)
    owner = env.velocity_filter
    while not isinstance(getattr(owner, "shield", None), Shield):
        if not hasattr(owner, "inner"):
            raise ValueError(f"--method {method_name}: its filter holds no shield")
        owner = owner.inner
    recorder = Recorder(owner.shield)
    owner.shield = recorder
    for s in range(seed, seed + episodes):
        run_episode(env, None, s)
    return recorder.calls, recorder.shield


def replay(calls: list, shields: dict[str, Shield], passes: int) -> dict[str, dict[str, np.ndarray]]:
    """Per shield: the time of every call (us) and whether it had no admissible command."""
    out = {name: {"us": [], "unsafe": []} for name in shields}
    names = list(shields)
    for k in range(passes):
        for i, call in enumerate(calls):
            order = names if (i + k) % 2 else names[::-1]
            for name in order:
                sh = shields[name]
                if call is None:
                    sh.reset()
                    continue
                args, kwargs = call
                t = time.perf_counter()
                d = sh(*args, **kwargs)
                out[name]["us"].append((time.perf_counter() - t) * 1e6)
                out[name]["unsafe"].append(not d.safe)
    return {n: {key: np.array(v) for key, v in r.items()} for n, r in out.items()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--other", type=Path, required=True, help="another checkout's uavnav_mj/safety/shield.py")
    p.add_argument("--other-kernels", type=Path, default=None,
                   help="that checkout's uavnav_mj/safety/shieldloop.py: the other shield runs on its kernels")
    p.add_argument("--world", default="DenseStatic")
    p.add_argument("--method", default="goal-cbf-tracked", help="a method with no policy and a shielded filter")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=5000, help="first tuning seed (default 5000)")
    p.add_argument("--passes", type=int, default=3)
    args = p.parse_args(argv)
    try:
        check_tuning_seeds(args.seed, args.episodes)
        if method(args.method).uses_policy:
            raise ValueError(f"--method {args.method} flies a policy: name one that does not (goal-cbf-tracked)")
        if args.passes < 1:
            raise ValueError(f"--passes {args.passes}: expected a positive number")
        other = load_shield_class(args.other, args.other_kernels)
        calls, shield = record(args.world, args.method, args.seed, args.episodes)
    except (ValueError, FileNotFoundError, ImportError) as exc:
        p.error(str(exc))
    shields = {"this": Shield(shield.params, shield.model), "other": other(shield.params, shield.model)}
    res = replay(calls, shields, args.passes)
    n = sum(c is not None for c in calls)
    print(f"{args.world}, {args.method}, seeds {args.seed}-{args.seed + args.episodes - 1}: {n} calls x {args.passes}")
    for name, r in res.items():
        us, unsafe = r["us"], r["unsafe"]
        print(f"  {name:5s} p50 {np.percentile(us, 50):6.0f} us  p99 {np.percentile(us, 99):6.0f} us  mean of the "
              f"{unsafe.sum() // args.passes} decisions with no admissible command {us[unsafe].mean():6.0f} us")
    if not np.array_equal(res["this"]["unsafe"], res["other"]["unsafe"]):
        print("  the two shields decided differently: their timings are not of the same work")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
