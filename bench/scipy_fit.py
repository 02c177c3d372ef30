#!/usr/bin/python3
"""The SciPy comparison of the calibration benchmark: the script a researcher would typically
write to fit the two-regime h with linear f to a trace (solve_ivp + least_squares), run on the
same 5000-sample traces as fitting_bench (written by `fitting_bench --write-traces DIR`).

    scipy_fit.py DIR        (Debian's python3-scipy, python3-numpy)

Two variants, both from the same start (every parameter 30 % off the truth, a generous start;
poncelet_fit needs none):
  typical   h switches inside the right-hand side (np.where on z), solve_ivp (RK45, rtol 1e-8,
            atol 1e-11) steps across the discontinuity; the stop is a terminal event on v = 0;
  events    the same, but integrated region by region with the switch located by an event, as
            poncelet_fit does with CVODE.
Prints a Markdown table: variant, trace, seconds (best of 3), evaluations, |fitted/true - 1|.
"""
import csv
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

TRUTH = np.array([1.6, 0.55, 0.012, 60.0])  # h1, h2 (kg/m), z_s (m), k (N/m)


def read(path):
    meta, rows = {}, []
    with open(path) as fh:
        for line in fh:
            if line.startswith("#"):
                k, v = line[1:].strip().split("=", 1)
                meta[k.strip()] = float(v)
            else:
                break
        reader = csv.DictReader([line] + fh.readlines())
        for r in reader:
            rows.append((float(r["t"]), float(r["z"]), float(r["v"])))
    t, z, v = (np.array(c) for c in zip(*rows))
    return meta["mass"], meta.get("g", 9.81), meta["v0"], t, z, v


def trajectory(p, m, g, v0, t, events):
    h1, h2, zs, k = p
    stop = lambda _t, y: y[1]  # noqa: E731
    stop.terminal, stop.direction = True, -1
    out_z, out_v = np.empty_like(t), np.empty_like(t)
    if not events:
        rhs = lambda _t, y: [y[1], g - (k * y[0] + np.where(y[0] < zs, h1, h2) * y[1] * abs(y[1])) / m]  # noqa: E731
        s = solve_ivp(rhs, (0, t[-1]), [0.0, v0], dense_output=True, events=stop, rtol=1e-8, atol=1e-11)
        t_end, nfev = s.t[-1], s.nfev
        y = s.sol(np.minimum(t, t_end))
        out_z[:], out_v[:] = y[0], np.where(t < t_end, y[1], 0.0)
        return out_z, out_v, nfev
    # Region by region: integrate with h1 until z = z_s (event), restart with h2 there.
    switch = lambda _t, y: y[0] - zs  # noqa: E731
    switch.terminal, switch.direction = True, 1
    rhs1 = lambda _t, y: [y[1], g - (k * y[0] + h1 * y[1] * abs(y[1])) / m]  # noqa: E731
    rhs2 = lambda _t, y: [y[1], g - (k * y[0] + h2 * y[1] * abs(y[1])) / m]  # noqa: E731
    a = solve_ivp(rhs1, (0, t[-1]), [0.0, v0], dense_output=True, events=[stop, switch], rtol=1e-8, atol=1e-11)
    nfev, t1 = a.nfev, a.t[-1]
    pieces = [(0.0, t1, a.sol)]
    if a.status == 1 and len(a.t_events[1]):
        b = solve_ivp(rhs2, (t1, t[-1]), a.y[:, -1], dense_output=True, events=stop, rtol=1e-8, atol=1e-11)
        nfev += b.nfev
        pieces.append((t1, b.t[-1], b.sol))
    t_end = pieces[-1][1]
    stopped = t_end < t[-1]
    for lo, hi, sol in pieces:
        sel = (t >= lo) & (t <= hi)
        y = sol(t[sel])
        out_z[sel], out_v[sel] = y[0], y[1]
    after = t > t_end
    out_z[after] = pieces[-1][2](t_end)[0]
    out_v[after] = 0.0 if stopped else pieces[-1][2](t_end)[1]
    return out_z, out_v, nfev


def fit(path, events):
    m, g, v0, t, z, v = read(path)
    scale_z, scale_v = z.max(), v0
    count = {"rhs": 0}

    def residuals(p):
        zz, vv, n = trajectory(p, m, g, v0, t, events)
        count["rhs"] += n
        return np.concatenate([(zz - z) / scale_z, (vv - v) / scale_v])

    start = TRUTH * 1.3
    r = least_squares(residuals, start, bounds=([0, 0, 0, 0], [20, 20, 0.2, 1e4]), x_scale=TRUTH)
    return r.x, r.nfev, count["rhs"]


def main():
    folder = sys.argv[1]
    print("| variant | trace | seconds (best of 3) | least_squares evaluations | RHS evaluations | h1 | h2 | z_s | k |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for variant in ("typical", "events"):
        for name in ("clean", "noisy"):
            best = 1e9
            for _ in range(3):
                t0 = time.perf_counter()
                x, nfev, rhs = fit(f"{folder}/{name}.csv", variant == "events")
                best = min(best, time.perf_counter() - t0)
            err = np.abs(x / TRUTH - 1)
            print(f"| {variant} | {name} | {best:.2f} | {nfev} | {rhs} | "
                  + " | ".join(f"{e:.1e}" for e in err) + " |")


if __name__ == "__main__":
    main()
