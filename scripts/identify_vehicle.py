"""Identify the closed-loop vehicle model (uavnav_mj.safety.vehicle) from the MuJoCo quadrotor.

Flies step responses of the velocity setpoint in an empty arena (from rest, braking, reversal and
90-degree turns at 1-5 m/s), fits (k, delay, accel_max) of

    dv/dt = clip_norm(k (u(t - delay) - v), accel_max)

by least squares on the flown velocity (a grid over all three), then measures what the safety
filter needs: the largest position error of a 2 s prediction from every 0.1 s of every flight,
and the braking distance from each speed (flown against predicted). Writes
docs/results/vehicle_model.json (``--json``) and prints the figures.

    .venv/bin/python scripts/identify_vehicle.py
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.safety.vehicle import IDENTIFIED, VehicleModel, fly, simulate_log

DT = 0.01
SPEEDS = (1.0, 2.0, 3.0, 4.0, 5.0)
HORIZON = 2.0


def manoeuvres() -> dict[str, tuple]:
    """name -> (schedule(t), duration): each starts with 1 s of hover, then steps at t = 1 and t = 4."""
    out = {}
    for s in SPEEDS:
        out[f"rest->{s:g}"] = (lambda t, s=s: (s, 0.0) if t >= 1.0 else (0.0, 0.0), 4.0)
        out[f"brake {s:g}->0"] = (lambda t, s=s: (s, 0.0) if 1.0 <= t < 4.0 else (0.0, 0.0), 7.0)
        out[f"reverse {s:g}->-{s:g}"] = (lambda t, s=s: (0.0, 0.0) if t < 1.0 else ((s, 0.0) if t < 4.0 else (-s, 0.0)),
                                         7.0)
        out[f"turn90 {s:g}"] = (lambda t, s=s: (0.0, 0.0) if t < 1.0 else ((s, 0.0) if t < 4.0 else (0.0, s)), 7.0)
    return out


def fit(logs: dict[str, dict]) -> tuple[VehicleModel, float]:
    """Grid least squares on the velocity (RMS over all samples after the first step)."""
    ks = np.arange(1.5, 5.01, 0.05)
    accs = np.arange(3.5, 5.51, 0.05)
    kk, aa = (g.ravel() for g in np.meshgrid(ks, accs, indexing="ij"))
    best = (math.inf, None)
    for lag in range(0, 21):
        sse = np.zeros(len(kk))
        count = 0
        for log in logs.values():
            u, v_true = log["u"], log["v"]
            v = np.repeat(v_true[:1], len(kk), axis=0)
            for i in range(len(u) - 1):
                cmd = u[i - lag] if i >= lag else u[0]
                acc = kk[:, None] * (cmd - v)
                na = np.hypot(acc[:, 0], acc[:, 1])
                scale = np.minimum(1.0, aa / np.maximum(na, 1e-12))
                v = v + acc * scale[:, None] * DT
                err = v - v_true[i + 1]
                sse += err[:, 0] ** 2 + err[:, 1] ** 2
                count += 1
        j = int(np.argmin(sse))
        rms = math.sqrt(sse[j] / count)
        if rms < best[0]:
            best = (rms, VehicleModel(k=round(float(kk[j]), 3), delay=lag * DT, accel_max=round(float(aa[j]), 3)))
    return best[1], best[0]


def prediction_errors(model: VehicleModel, logs: dict[str, dict]):
    """Position error of a HORIZON-s prediction started every 0.1 s of every flight (the model starts
    from the true state and is fed the logged setpoints).

    Returns (largest error per manoeuvre, largest error at each horizon step over all flights,
    windows): ``windows`` is a list of (demanded change |u - v0| m/s, max over t of error / t m/s),
    from which the error bound ``(a + b |u - v0|) t`` is fitted."""
    n_h = round(HORIZON / DT)
    lag = round(model.delay / DT)
    steps = np.arange(1, n_h + 1) * DT
    out, profile, windows = {}, np.zeros(n_h + 1), []
    for name, log in logs.items():
        worst = 0.0
        for i0 in range(0, len(log["t"]) - n_h, 10):
            u = log["u"][i0:i0 + n_h + 1]
            p, _ = simulate_log(model, log["p"][i0], log["v"][i0], u, DT, u_before=log["u"][max(0, i0 - lag):i0])
            err = np.hypot(*(p - log["p"][i0:i0 + n_h + 1]).T)
            worst = max(worst, float(err.max()))
            profile = np.maximum(profile, err)
            change = float(np.max(np.hypot(*(u - log["v"][i0]).T)))
            windows.append((change, float(np.max(err[1:] / steps))))
        out[name] = round(worst, 3)
    return out, profile, windows


def error_bound(windows: list[tuple[float, float]]) -> tuple[float, float]:
    """(a, b) of the line a + b x that lies above every window's (change x, error rate y) and is
    lowest on average over the windows (a grid over the slope b; a is then the smallest that covers)."""
    x, y = np.array(windows).T
    best = (math.inf, 0.0, 0.0)
    for b in np.linspace(0.0, float(y.max() / max(x.max(), 1e-9)) * 2, 401):
        a = max(0.0, float(np.max(y - b * x)))
        score = float(np.mean(a + b * x))
        if score < best[0]:
            best = (score, a, float(b))
    return best[1], best[2]


def braking(model: VehicleModel, logs: dict[str, dict]) -> list[dict[str, float]]:
    rows = []
    for s in SPEEDS:
        log = logs[f"brake {s:g}->0"]
        i0 = int(np.searchsorted(log["t"], 4.0 - 1e-9))
        x = log["p"][i0:, 0]
        rows.append({"speed": s, "flown_m": round(float(x.max() - x[0]), 3),
                     "model_m": round(model.braking_distance(s), 3),
                     "speed_at_brake": round(float(log["v"][i0, 0]), 3)})
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, default=Path("docs/results/vehicle_model.json"))
    args = p.parse_args(argv)
    started = time.time()
    logs = {name: fly(sched, duration) for name, (sched, duration) in manoeuvres().items()}
    model, rms = fit(logs)
    errors, profile, windows = prediction_errors(model, logs)
    steps = np.arange(1, len(profile)) * DT
    error_rate = float(np.max(profile[1:] / steps))
    e_a, e_b = error_bound(windows)
    brake = braking(model, logs)
    model = VehicleModel(model.k, model.delay, model.accel_max, position_error=max(errors.values()),
                         error_rate=math.ceil(e_a * 1000) / 1000, error_per_change=math.ceil(e_b * 1000) / 1000)
    doc = {
        "model": {"k": model.k, "time_constant_s": round(1 / model.k, 3), "delay_s": model.delay,
                  "accel_max": model.accel_max, "position_error_2s_m": model.position_error},
        "velocity_rms_m_s": round(rms, 4),
        "position_error_2s_m_by_manoeuvre": errors,
        "position_error_by_horizon_m": {f"{t:g}": round(float(profile[round(t / DT)]), 3)
                                        for t in (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0)},
        "position_error_rate_m_per_s": round(error_rate, 3),
        "error_bound": {"form": "|p - p_model|(t) <= (error_rate + error_per_change |u - v0|) t",
                        "error_rate_m_per_s": model.error_rate, "error_per_change": model.error_per_change,
                        "windows": len(windows)},
        "braking": brake,
        "shipped": {"k": IDENTIFIED.k, "delay": IDENTIFIED.delay, "accel_max": IDENTIFIED.accel_max,
                    "position_error": IDENTIFIED.position_error, "error_rate": IDENTIFIED.error_rate,
                    "error_per_change": IDENTIFIED.error_per_change},
        "command": "python scripts/identify_vehicle.py", "versions": provenance.software_versions(),
        "wall_time_s": round(time.time() - started, 1),
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"identified: k = {model.k} 1/s (time constant {1 / model.k:.3f} s), delay = {model.delay:.2f} s, "
          f"accel_max = {model.accel_max} m/s^2; velocity RMS {rms:.4f} m/s")
    print(f"largest 2 s position prediction error: {model.position_error:.3f} m; by horizon: "
          + ", ".join(f"{t:.1f} s {profile[round(t / DT)]:.3f}" for t in (0.2, 0.5, 1.0, 1.5, 2.0))
          + f" m; error <= {error_rate:.3f} m/s * t")
    print(f"error bound over {len(windows)} windows: |p - p_model| <= ({model.error_rate} + {model.error_per_change} "
          f"|u - v0|) t")
    for name, e in errors.items():
        print(f"  {name:<18} {e:.3f} m")
    print("braking distance from speed (flown | model):")
    for r in brake:
        print(f"  {r['speed']:.0f} m/s: {r['flown_m']:.2f} m | {r['model_m']:.2f} m")
    if model != IDENTIFIED:
        print(f"NOTE: uavnav_mj.safety.vehicle.IDENTIFIED holds {IDENTIFIED}; update it to these figures")
    print(f"-> {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
