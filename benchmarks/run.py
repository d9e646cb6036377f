"""bnp's benchmark suite: every comparison runs both sides in the same process run, on the same points.

    python benchmarks/run.py [--quick] [--sizes 1e6 1e7 1e8] [--json FILE]

Prints a table per section and writes a JSON record (default benchmarks/results/bench-DATE.json):

- kernel: points per second of bnp.evaluate (all cube variables) on random points of the valid domain, one core
  and all cores; the T_l/T_s solve of eq. (Gratio) alone against brentq point by point; the per-point baseline (a Python loop calling scipy's brentq on eq. Gratio, then the forces) and
  xyzpy's Runner.run_combos on that same per-point function over a 10^4-point grid; the ratios; what bounds the
  kernel (the in-cache cost of one NumPy pass against the kernel's cost per point; whole arrays against pieces and a
  measured triad bandwidth for memory traffic; and the same equations fused into one compiled loop per point,
  benchmarks/fused.py with numba, as the arithmetic bound bnp.evaluate is measured against).
- end to end: `bnp run` of studies of the given sizes: wall time, peak resident memory, CPU use, bytes stored,
  and the ratio to the I/O floor (xarray.Dataset.to_netcdf of the same variables, shape, chunks and filters from
  memory; netCDF4 compresses in one thread with zlib, bnp in every worker with ISA-L where installed;
  skipped where the dataset would not fit comfortably in memory).
- thresholds: the closed form against the generic extraction from a cube, points per second.
Absolute times drift on a shared machine; the ratios are the result.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import bnp
from bnp.physics import dynamics, forces, mixture, temperature
from bnp.variables import VARIABLES

OUT_VARS = [v for v in VARIABLES]


def sample(n, seed=2006):
    rng = np.random.default_rng(seed)
    return dict(e=rng.uniform(0.0, 1.0, n), phi=rng.uniform(0.01, 0.6, n),
                phi_ratio=np.where(rng.random(n) < 0.5, 1e-8, 10 ** rng.uniform(-3, 1, n)),
                size_ratio=10 ** rng.uniform(-0.5, 1.5, n), density_ratio=10 ** rng.uniform(-2, 2, n))


def per_point(e, phi, phi_ratio, size_ratio, density_ratio):
    """The model at one point as a physicist writes it first: scalars, brentq on eq. (Gratio), then the rest."""
    d = 3
    m = density_ratio * size_ratio**d
    phi_l, phi_s = phi * phi_ratio / (1 + phi_ratio), phi / (1 + phi_ratio)
    chi = mixture.contact_values(phi_l, phi_s, size_ratio, d)
    Z_l, Z_s = mixture.compressibility_factors(phi_l, phi_s, size_ratio, *chi, d)
    C = temperature.gratio_coefficients(phi_l, phi_s, size_ratio, m, *chi, e, e, e, d)
    T = brentq_T_ratio(tuple(float(x) for x in C), m)
    F = forces.segregation_forces(Z_l / Z_s, T, size_ratio, m, d)
    a = dynamics.alpha(m, Z_l / Z_s, T)
    T_bed = dynamics.bed_temperature(phi_s, 10.0, size_ratio, e)
    b = dynamics.beta(dynamics.beta_0(phi_s, chi[1], size_ratio, m, d), 0.01, T_bed)
    out = dict(T_ratio=T, Z_l=Z_l, Z_s=Z_s, chi_ll=chi[0], chi_ls=chi[1], chi_ss=chi[2], **F, alpha=a, beta=b,
               T_bed=T_bed, u_rel=dynamics.steady_velocity(a, b, 5.0), rise_time=dynamics.rise_time(a, b, 5.0, 0.01),
               regime=np.sign(F["F_net"]), mass_ratio=m, density_ratio=density_ratio)
    return tuple(float(out[v]) for v in OUT_VARS)


def gratio_coefficients_of(args):
    e, R = args["e"], args["size_ratio"]
    m = args["density_ratio"] * R**3
    phi_l, phi_s = mixture.species_volume_fractions(args["phi"], args["phi_ratio"])
    chis = mixture.contact_values(phi_l, phi_s, R, 3)
    return temperature.gratio_coefficients(phi_l, phi_s, R, m, *chis, e, e, e, 3), m


def brentq_T_ratio(c, m):
    return brentq(lambda RT: temperature.gratio_residual(RT, *c, m), 1e-12, 1e15, xtol=1e-300,
                  rtol=4 * np.finfo(float).eps, maxiter=500)


def cpu_ticks():
    """(steal, total) jiffies of all CPUs from /proc/stat, or None off Linux: the time the hypervisor gave to
    other guests, which makes absolute rates on a shared VM drift."""
    try:
        with open("/proc/stat") as fh:
            fields = [int(v) for v in fh.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    return fields[7] if len(fields) > 7 else 0, sum(fields[:8])


def steal_since(start):
    now = cpu_ticks()
    if start is None or now is None or now[1] == start[1]:
        return float("nan")
    return (now[0] - start[0]) / (now[1] - start[1])


def timed(fn, repeat=1):
    best, result = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def evaluate_all_cores(args, workers):
    n = len(args["e"])
    parts = np.array_split(np.arange(n), workers * 4)
    with cf.ThreadPoolExecutor(workers) as pool:
        list(pool.map(lambda idx: bnp.evaluate(**{k: v[idx] for k, v in args.items()}), parts))


def triad_bandwidth(n=20_000_000):
    b, c = np.random.rand(n), np.random.rand(n)
    a = np.empty(n)
    t, _ = timed(lambda: np.add(b, c, out=a), repeat=5)
    return 3 * 8 * n / t


def in_cache_pass_seconds(piece, repeat=200):
    """Seconds per element of one NumPy operation on piece-sized arrays in cache (a multiply into a new array, as
    the kernel's expressions do)."""
    a, b = np.random.rand(piece) + 0.5, np.random.rand(piece) + 0.5

    def passes():
        for _ in range(repeat):
            a * b                          # (each result freed at once, as the kernel's temporaries are)

    t, _ = timed(passes, repeat=5)
    return t / repeat / piece


def bench_kernel(n_points, loop_points, grid_side):
    rows, record = [], {}
    workers = os.cpu_count() or 1
    for n in n_points:
        args = sample(n)
        repeat = 5 if n <= 10**6 else 2                    # best of several: the machine is shared
        start = cpu_ticks()
        t1, _ = timed(lambda: bnp.evaluate(**args), repeat=repeat)
        steal = steal_since(start)
        tn, _ = timed(lambda: evaluate_all_cores(args, workers), repeat=repeat)
        rows.append((f"bnp.evaluate, {n:.0e} points, one core", n / t1,
                     f"CPU time stolen by the hypervisor meanwhile: {steal:.0%}"))
        rows.append((f"bnp.evaluate, {n:.0e} points, {workers} cores", n / tn, f"x{t1 / tn:.2f} over one core"))
        record[f"kernel_{n}"] = {"one_core": n / t1, "all_cores": n / tn, "cores": workers, "steal_one_core": steal}
    # the T_l/T_s solve of eq. (Gratio) alone: vectorised against brentq point by point, same points
    C, m = gratio_coefficients_of(sample(n_points[-1], seed=11))
    piece = bnp.model.PIECE                          # in the pieces bnp.evaluate uses, so that it stays in cache
    t_solve, _ = timed(lambda: [temperature.temperature_ratio(*(c[i:i + piece] for c in C), m[i:i + piece])
                                for i in range(0, len(m), piece)], repeat=2)
    k = loop_points
    C_k, m_k = tuple(c[:k] for c in C), m[:k]
    t_solve_loop, ref_T = timed(lambda: [brentq_T_ratio(tuple(float(c[i]) for c in C_k), m_k[i]) for i in range(k)])
    solve_diff = float(np.max(np.abs(temperature.temperature_ratio(*C_k, m_k) - ref_T) / np.array(ref_T)))
    rows.append((f"T_l/T_s solve alone, {n_points[-1]:.0e} points", n_points[-1] / t_solve,
                 f"x{(n_points[-1] / t_solve) / (k / t_solve_loop):.0f} over brentq per point; max rel. diff "
                 f"{solve_diff:.1e}"))
    record["T_ratio_solve"] = {"points_per_s": n_points[-1] / t_solve, "brentq_points_per_s": k / t_solve_loop,
                               "max_rel_diff": solve_diff}
    args = sample(loop_points, seed=7)
    t_loop, ref = timed(lambda: [per_point(*(args[k][i] for k in args)) for i in range(loop_points)])
    vec = bnp.evaluate(**args)                       # (only its values: the rates are timed above)
    diff = max(float(np.nanmax(np.abs(vec["T_ratio"].values - np.array([r[0] for r in ref])) /
                             np.array([r[0] for r in ref]))), 0.0)
    baseline_a = loop_points / t_loop
    rows.append(("(a) per-point brentq loop", baseline_a, f"bnp one core / (a) = x{record[f'kernel_{n_points[-1]}']['one_core'] / baseline_a:.0f}"))
    record["baseline_a"] = {"points_per_s": baseline_a, "max_rel_diff_T_ratio": diff,
                            "ratio_one_core": record[f"kernel_{n_points[-1]}"]["one_core"] / baseline_a}
    try:
        import xyzpy

        axes = dict(e=np.linspace(0.5, 1.0, grid_side), phi=np.linspace(0.1, 0.6, grid_side),
                    size_ratio=np.geomspace(1, 10, grid_side), density_ratio=np.geomspace(0.1, 10, grid_side))
        # xyzpy refuses an output named like an input coordinate: leave density_ratio out of its outputs
        names = [v for v in OUT_VARS if v != "density_ratio"]
        fn = lambda **kw: per_point(**kw)[:-1]
        runner = xyzpy.Runner(fn, var_names=names, fn_args=["e", "phi", "phi_ratio", "size_ratio", "density_ratio"],
                              constants={"phi_ratio": 1e-8})
        t_xyz, _ = timed(lambda: runner.run_combos(axes, verbosity=0))
        n_grid = grid_side**4
        mesh = np.meshgrid(*axes.values(), indexing="ij")
        t_grid, _ = timed(lambda: bnp.evaluate(**dict(zip(axes, mesh)), phi_ratio=1e-8), repeat=5)
        rows.append((f"(b) xyzpy Runner.run_combos, {n_grid} points", n_grid / t_xyz,
                     f"bnp on the same grid / (b) = x{t_xyz / t_grid:.0f}"))
        record["baseline_b_xyzpy"] = {"points_per_s": n_grid / t_xyz, "ratio": t_xyz / t_grid, "grid": n_grid,
                                      "xyzpy": xyzpy.__version__}
    except ImportError:
        rows.append(("(b) xyzpy", float("nan"), "not installed: pip install -e '.[bench]'"))
    # what bounds the kernel: the bare kernel on pieces that stay in cache (32768 points: ~0.25 MB per array)
    # against the same kernel on whole arrays (main-memory traffic); alike rates mean arithmetic bounds it.
    from bnp.defaults import MODEL_DEFAULTS, SHAKING_DEFAULTS
    from bnp.physics.model import OUTPUTS, evaluate_arrays

    args = sample(n_points[-1], seed=3)
    options = dict(dimension=MODEL_DEFAULTS["dimension"], equipartition=False,
                   drag_prefactor=MODEL_DEFAULTS["drag_prefactor"], Gamma=SHAKING_DEFAULTS["Gamma"],
                   amplitude_ratio=SHAKING_DEFAULTS["amplitude_ratio"], bed_height=SHAKING_DEFAULTS["bed_height"])
    kw = lambda sl: dict(e_ll=args["e"][sl], e_ls=args["e"][sl], e_ss=args["e"][sl], phi=args["phi"][sl],
                         phi_ratio=args["phi_ratio"][sl], size_ratio=args["size_ratio"][sl],
                         density_ratio=args["density_ratio"][sl], **options)
    n = len(args["e"])
    t_whole, _ = timed(lambda: evaluate_arrays(**kw(slice(None))), repeat=2)
    t_cached, _ = timed(lambda: [evaluate_arrays(**kw(slice(i, i + piece))) for i in range(0, n, piece)], repeat=2)
    whole, cached = n / t_whole, n / t_cached
    bw = triad_bandwidth()
    per_pass = in_cache_pass_seconds(piece)
    passes = 1.0 / cached / per_pass
    solve_share = (t_solve / n_points[-1]) * cached            # the solve's time per point over the kernel's
    memory = cached > 1.3 * whole
    verdict = (f"arithmetic in NumPy's one pass over the piece per operation, not memory traffic: the kernel costs "
               f"as much as {passes:.0f} in-cache passes ({per_pass * 1e9:.2f} ns per element each, a multiply "
               f"measured alongside) per point, the T_l/T_s solve (divisions and roots) {solve_share:.0%} of it"
               + (f"; whole arrays, at {whole / cached:.0%} of it, are bound by memory traffic (triad "
                  f"{bw / 1e9:.1f} GB/s), hence the pieces" if memory else ""))
    rows.append((f"bare kernel, whole arrays of {n:.0e}", whole, ""))
    rows.append((f"bare kernel, cache-sized pieces of {piece}", cached, f"bound by {verdict}"))
    record["bound"] = {"whole_points_per_s": whole, "cached_points_per_s": cached, "whole_over_cached": whole / cached,
                       "triad_GBps": bw / 1e9, "in_cache_pass_ns": per_pass * 1e9,
                       "equivalent_passes_per_point": passes, "solve_share": solve_share, "verdict": verdict}
    # the arithmetic bound: the same equations fused into one compiled loop per point (benchmarks/fused.py)
    try:
        import fused
    except ImportError:
        rows.append(("fused compiled kernel (numba)", float("nan"), "not installed: pip install -e '.[bench]'"))
        return rows, record
    args = sample(n_points[0], seed=5)
    fused.evaluate(*(v[:10] for v in args.values()))                  # compile outside the timing
    t_fused, out = timed(lambda: fused.evaluate(*args.values()), repeat=5)
    t_bnp, ds = timed(lambda: bnp.evaluate(**args), repeat=5)
    out = dict(zip(OUTPUTS, out))                                     # fused.kernel writes OUTPUTS' order
    diff = float(np.nanmax(np.abs(out["T_ratio"] - ds.T_ratio.values) / ds.T_ratio.values))
    scale = sum(np.abs(out[f]) for f in ("F_A", "F_T", "F_st", "F_dyn"))
    diff_F = float(np.nanmax(np.abs(out["F_net"] - ds.F_net.values) / scale))
    rows.append((f"fused compiled kernel (numba), {n_points[0]:.0e} points", n_points[0] / t_fused,
                 f"bnp.evaluate on the same points runs at {t_fused / t_bnp:.0%} of it; max rel. diff T_l/T_s "
                 f"{diff:.1e}, F_net {diff_F:.1e} of its terms"))
    record["fused"] = {"points_per_s": n_points[0] / t_fused, "bnp_points_per_s": n_points[0] / t_bnp,
                       "bnp_over_fused": t_fused / t_bnp, "max_rel_diff_T_ratio": diff, "max_diff_F_net": diff_F,
                       "numba": fused.numba.__version__}
    return rows, record


SPEC = """
name = "bench-{n}"
[axes]
e = {{ start = 0.5, stop = 1.0, num = {a} }}
phi = {{ start = 0.05, stop = 0.6, num = {b} }}
phi_ratio = 1e-8
size_ratio = {{ start = 1.0, stop = 10.0, num = {c} }}
density_ratio = {{ start = 0.1, stop = 10.0, num = {d}, log = true }}
"""


def shape_for(n):
    side = round(n ** 0.25)
    return side, side, side, max(1, round(n / side**3))


def bench_e2e(sizes, floor_limit):
    rows, record = [], {}
    for n in sizes:
        shape = shape_for(int(n))
        points = math.prod(shape)
        with tempfile.TemporaryDirectory() as tmp:
            spec = Path(tmp) / "s.toml"
            spec.write_text(SPEC.format(n=int(n), a=shape[0], b=shape[1], c=shape[2], d=shape[3]))
            # the child reports its own peak (VmHWM, reset at exec: getrusage of children would include the
            # memory of this process at fork time) and CPU time
            # and the wall and CPU time of the run itself, after the imports, for the cores busy while it computes
            code = ("import resource, sys, time, bnp; cpu = lambda: sum(resource.getrusage(resource.RUSAGE_SELF)[:2]); "
                    "t0, c0 = time.perf_counter(), cpu(); "
                    "p = bnp.run_study(bnp.load_spec(sys.argv[1]), store=sys.argv[2], progress=False); "
                    "t1, c1 = time.perf_counter(), cpu(); "
                    "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1]; "
                    "print(p); print(c1); print(int(hwm) * 1024); print((c1 - c0) / (t1 - t0))")
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-c", code, str(spec), tmp], capture_output=True, text=True)
            wall = time.perf_counter() - t0
            if r.returncode:
                raise RuntimeError(r.stderr)
            path, cpu_s, peak, busy = r.stdout.strip().splitlines()[-4:]
            cube = Path(path)
            stored = cube.stat().st_size
            cpu, busy = float(cpu_s) / wall, float(busy)
            peak = int(peak)
            entry = {"points": points, "shape": shape, "wall_s": wall, "peak_rss_bytes": peak, "cpu_cores_busy": cpu,
                     "cpu_cores_busy_computing": busy, "bytes_stored": stored}
            note = (f"{wall:.1f} s, peak RSS {peak / 2**20:.0f} MiB, {busy:.2f} cores busy computing ({cpu:.2f} with "
                    f"the imports), {stored / 2**20:.0f} MiB")
            raw = points * 19 * 8
            if raw <= floor_limit:

                ds = bnp.open_cube(cube).load()
                enc = {v: {"zlib": True, "complevel": 1, "shuffle": True,
                           "chunksizes": ds[v].encoding["chunksizes"]} for v in ds.data_vars}
                ds = ds.drop_encoding()
                floor, _ = timed(lambda: ds.to_netcdf(Path(tmp) / "floor.nc", engine="netcdf4", encoding=enc))
                floor_bytes = (Path(tmp) / "floor.nc").stat().st_size
                entry["io_floor_s"] = floor
                entry["io_floor_bytes"] = floor_bytes
                entry["ratio_to_floor"] = wall / floor
                note += (f"; I/O floor {floor:.1f} s ({floor_bytes / 2**20:.0f} MiB, zlib in one thread), "
                         f"ratio x{wall / floor:.2f}")
                del ds
            rows.append((f"bnp run, {points:.2e} points", points / wall, note))
            record[f"e2e_{points}"] = entry
    return rows, record


def bench_thresholds(n_lines):
    from bnp.cube.spec import parse_spec

    side = max(2, round(n_lines ** (1 / 3)))
    e = np.linspace(0.9, 0.999, side)
    phi = np.linspace(0.1, 0.6, side)
    R = np.linspace(1.2, 4.0, side)
    E, P, S = np.meshgrid(e, phi, R, indexing="ij")
    t_exact, _ = timed(lambda: bnp.exact_thresholds(e=E, phi=P, phi_ratio=1e-8, size_ratio=S), repeat=3)
    with tempfile.TemporaryDirectory() as tmp:
        spec = parse_spec(f"""
name = "bench-thr"
[axes]
e = {{ start = 0.9, stop = 0.999, num = {side} }}
phi = {{ start = 0.1, stop = 0.6, num = {side} }}
size_ratio = {{ start = 1.2, stop = 4.0, num = {side} }}
density_ratio = {{ start = 0.05, stop = 20, num = 60, log = true }}
[output]
variables = ["F_net"]
""")
        cube = bnp.open_cube(bnp.run_study(spec, store=tmp)).load()
        t_generic, _ = timed(lambda: bnp.thresholds(cube), repeat=1)
    lines = side**3
    rows = [(f"closed-form thresholds, {lines} lines", lines / t_exact, ""),
            (f"extraction from a cube, {lines} lines x 60", lines / t_generic, f"closed form x{t_generic / t_exact:.0f} faster")]
    return rows, {"thresholds": {"lines": lines, "exact_per_s": lines / t_exact, "generic_per_s": lines / t_generic}}


def bench_fit(n_rows):
    """bnp fit of a SYNTHETIC table (made by tests/analysis/synthetic.py in a temporary folder, never kept): T_ratio
    at n_rows (mass ratio, size ratio) points, e and phi free, with profiles. Baseline: the same model evaluations
    done row by row with bnp.evaluate (timed on 200 rows, scaled to the fit's evaluations)."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "analysis"))
    from synthetic import noisy, write_table

    from bnp.analysis.fit import fit

    rng = np.random.default_rng(12)
    m = np.exp(rng.uniform(np.log(0.3), np.log(50), n_rows))
    sr = rng.uniform(1.5, 3.0, n_rows)
    T = bnp.evaluate(e=0.93, phi=0.45, phi_ratio=1e-8, size_ratio=sr, mass_ratio=m).T_ratio.values
    obs, sig = noisy(T, 0.02, rng)
    with tempfile.TemporaryDirectory() as tmp:
        path = write_table(tmp, "bench-fit", {"mass_ratio": m, "size_ratio": sr}, {"T_ratio": obs},
                           errors={"T_ratio": sig}, conditions={"phi_ratio": 1e-8})
        t0 = time.perf_counter()
        result = fit(path, {"e": (0.5, 1.0), "phi": (0.1, 0.6)})
        seconds = time.perf_counter() - t0
    k = 200
    t_loop, _ = timed(lambda: [bnp.evaluate(e=0.93, phi=0.45, phi_ratio=1e-8, size_ratio=sr[i], mass_ratio=m[i])
                               for i in range(k)])
    loop_seconds = t_loop / k * n_rows * result.evaluations
    rows = [(f"fit, {n_rows} rows, 2 free, profiles", n_rows * result.evaluations / seconds,
             f"{seconds:.2f} s, {result.evaluations} evaluations; row-by-row x{loop_seconds / seconds:.0f} slower")]
    e = result.parameters["e"]
    return rows, {f"fit_{n_rows}": {"seconds": seconds, "evaluations": result.evaluations,
                                    "row_loop_seconds_estimate": loop_seconds, "e": e["value"], "e_ci95": e["ci95"]}}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes: a smoke test of the suite (seconds)")
    ap.add_argument("--sizes", nargs="+", type=float, default=None, help="end-to-end study sizes (points)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--only", nargs="+", choices=["kernel", "end to end", "thresholds", "fit"], default=None,
                    help="run only these sections")
    args = ap.parse_args()
    if args.quick:
        kernel_n, loop_n, side, sizes, lines, fit_rows = [10**4], 200, 4, args.sizes or [2e4], 200, 500
    else:
        kernel_n, loop_n, side, sizes, lines, fit_rows = [10**6, 10**7], 3000, 10, args.sizes or [1e6, 1e7, 1e8], \
            20000, 10**4
    record = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(), "machine": platform.platform(),
              "python": sys.version.split()[0], "numpy": np.__version__, "bnp": bnp.__version__, "quick": args.quick,
              "env": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OMP_NUM_THREADS")}}
    sections = [("kernel", lambda: bench_kernel(kernel_n, loop_n, side)),
                ("end to end", lambda: bench_e2e(sizes, floor_limit=4e9)),
                ("thresholds", lambda: bench_thresholds(lines)), ("fit", lambda: bench_fit(fit_rows))]
    for title, fn in sections:
        if args.only and title not in args.only:
            continue
        rows, rec = fn()
        record.update(rec)
        print(f"\n== {title}")
        print(f"{'what':<48}{'points/s':>14}  notes")
        for what, rate, note in rows:
            print(f"{what:<48}{rate:>14.4g}  {note}")
        sys.stdout.flush()
    out = Path(args.json or Path(__file__).parent / "results" / f"bench-{datetime.date.today()}.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=2, default=str))
    print(f"\nrecord: {out}")


if __name__ == "__main__":
    main()
