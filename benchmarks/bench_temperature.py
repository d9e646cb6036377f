"""Benchmark: the vectorised T_l/T_s solve of eq. (Gratio) against a per-point brentq loop, same points, same run.

    python benchmarks/bench_temperature.py [--points N] [--loop-points M] [--json FILE]

Reports points per second of each and their ratio (absolute times drift on a shared machine; ratios hold), and
the maximum relative difference between the two answers. Points are drawn uniformly over the valid domain
(log-uniform in the ratios), half in the tracer limit and half at finite phi_l/phi_s.
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np
from scipy.optimize import brentq

import bnp
from bnp.physics import mixture, temperature


def sample(n, rng):
    e = rng.uniform(0.0, 1.0, n)
    phi = rng.uniform(0.01, 0.6, n)
    q = np.where(rng.random(n) < 0.5, 1e-8, 10 ** rng.uniform(-3, 1, n))
    R = 10 ** rng.uniform(-0.5, 1.5, n)
    m = 10 ** rng.uniform(-2, 4, n)
    d = 3
    phi_l, phi_s = mixture.species_volume_fractions(phi, q)
    chis = mixture.contact_values(phi_l, phi_s, R, d)
    C = temperature.gratio_coefficients(phi_l, phi_s, R, m, *chis, e, e, e, d)
    return C, m


def per_point(C, m):
    out = np.empty(m.size)
    for i in range(m.size):
        c = tuple(float(x[i]) for x in C)
        f = lambda RT: temperature.gratio_residual(RT, *c, m[i])
        out[i] = brentq(f, 1e-12, 1e15, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)
    return out


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), result


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--loop-points", type=int, default=2_000)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    rng = np.random.default_rng(2006)
    C, m = sample(args.points, rng)
    t_vec, RT = best_of(lambda: temperature.temperature_ratio(*C, m), 3)
    k = args.loop_points
    sub = tuple(x[:k] for x in C)
    t_loop, RT_loop = best_of(lambda: per_point(sub, m[:k]), 1)
    t_vec_sub, RT_sub = best_of(lambda: temperature.temperature_ratio(*sub, m[:k]), 5)
    diff = float(np.max(np.abs(RT_sub - RT_loop) / RT_loop))
    # the whole model (all cube variables) on the same parameter draw
    rng = np.random.default_rng(7)
    n = args.points
    kw = dict(e=rng.uniform(0, 1, n), phi=rng.uniform(0.01, 0.6, n), phi_ratio=1e-8,
              size_ratio=10 ** rng.uniform(-0.5, 1.5, n), density_ratio=10 ** rng.uniform(-2, 2, n))
    t_eval, _ = best_of(lambda: bnp.evaluate(**kw), 3)
    rows = [
        ("T_ratio, vectorised (bnp)", args.points / t_vec),
        ("T_ratio, per-point brentq loop", k / t_loop),
        ("bnp.evaluate, all variables", n / t_eval),
    ]
    print(f"{'what':<34}{'points/s':>14}")
    for what, rate in rows:
        print(f"{what:<34}{rate:>14.4g}")
    print(f"ratio vectorised / per-point loop: {rows[0][1] / rows[1][1]:.0f}x "
          f"(on {k} shared points: {t_loop / t_vec_sub:.0f}x)")
    print(f"max relative difference vectorised vs brentq on shared points: {diff:.2e}")
    record = {"machine": platform.platform(), "numpy": np.__version__, "points": args.points, "loop_points": k,
              "rates": dict(rows), "max_rel_diff": diff}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(record, fh, indent=2)


if __name__ == "__main__":
    main()
