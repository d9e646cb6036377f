"""Spec -> lazy grid -> netCDF cube -> query: values, metadata, cache, atomic writes, a dask.distributed run."""

import logging
import os
import random
import signal
import subprocess
import sys
import time

import dask.array as da
import numpy as np
import pytest
import xarray as xr

import bnp
from bnp.cube.grid import chunk_shape, study_dataset
from bnp.cube.query import query
from bnp.cube.spec import parse_spec
from bnp.cube.store import cube_files

SPECS = {
    "window": """
name = "window"
[axes]
e = [0.9, 0.95, 1.0]
phi = 0.5
size_ratio = 2.5
density_ratio = { start = 0.1, stop = 10, num = 40, log = true }
""",
    "phase": """
name = "phase"
[axes]
e = 0.95
phi = [0.1, 0.3, 0.5]
phi_ratio = [1e-8, 0.1, 1.0]
size_ratio = { start = 1.0, stop = 8.0, num = 15 }
mass_ratio = { start = 1, stop = 1000, num = 20, log = true }
[model]
dimension = 2
[output]
chunk_points = 100
""",
    "equip": """
name = "equip"
[axes]
e = { start = 0.8, stop = 1.0, num = 5 }
phi = 0.4
size_ratio = [2.0, 3.0]
density_ratio = [0.3, 1.0, 3.0]
[model]
temperature = "equipartition"
e_ss = 0.9
[shaking]
Gamma = 3.0
bed_height = 20.0
[output]
variables = ["F_net", "rise_time", "regime"]
""",
    "point": """
name = "point"
[axes]
e = 0.9
phi = 0.5
size_ratio = 2.5
density_ratio = 1.0
""",
}


def grid_args(spec):
    return {a.name: (a.values[0] if a.scalar else a.values) for a in spec.axes}


@pytest.mark.parametrize("key", list(SPECS))
def test_cube_equals_evaluate_at_the_same_points(tmp_path, key):
    spec = parse_spec(SPECS[key])
    path = bnp.run_study(spec, store=tmp_path)
    cube = bnp.open_cube(path)
    assert cube.F_net.dims == spec.dims and cube.F_net.shape == spec.shape
    args = grid_args(spec)
    mesh = np.meshgrid(*[args[d] for d in spec.dims], indexing="ij")
    point_args = {**args, **dict(zip(spec.dims, mesh))}
    ref = bnp.evaluate(**point_args, dimension=spec.model["dimension"], temperature=spec.model["temperature"],
                       e_ss=spec.model["e_ss"], Gamma=spec.shaking["Gamma"], bed_height=spec.shaking["bed_height"])
    for name in cube.data_vars:
        np.testing.assert_array_equal(cube[name].values, ref[name].values, err_msg=name)
        assert cube[name].attrs["units"] and cube[name].attrs["long_name"]
    for name in cube.coords:
        assert cube[name].attrs["units"] and cube[name].attrs["long_name"], name


def test_chunks_encoded_by_the_workers_are_an_ordinary_netcdf4_file(tmp_path, monkeypatch):
    """The chunks go in pre-compressed (h5py write_direct_chunk), edge chunks padded. netCDF4 reads the file with
    its shuffle and deflate filters, the cube says what compressed it, and the values do not depend on the
    compressor: ISA-L (the default where installed) and the standard library's zlib give identical cubes."""
    import zlib

    import netCDF4

    from bnp.cube import store

    spec = parse_spec(SPECS["phase"])           # 3 x 3 x 15 x 20 in chunks of about 100 points: edge chunks
    default, default_deflate = bnp.run_study(spec, store=tmp_path / "default"), store.DEFLATE
    assert default_deflate in ("isal_zlib level 3", "zlib level 1")
    monkeypatch.setattr(store, "_deflate", zlib)
    monkeypatch.setattr(store, "_DEFLATE_LEVEL", 1)
    monkeypatch.setattr(store, "DEFLATE", "zlib level 1")
    plain = bnp.run_study(spec, store=tmp_path / "zlib")
    for path, said in ((default, default_deflate), (plain, "zlib level 1")):
        with netCDF4.Dataset(path) as nc:
            var = nc["F_net"]
            assert var.filters()["zlib"] and var.filters()["shuffle"] and var.filters()["complevel"] == 1
            assert any(n % c for n, c in zip(var.shape, var.chunking())), "the spec should have edge chunks"
            assert nc.getncattr("chunk_deflate") == said
            values = var[...].filled(np.nan)
        np.testing.assert_array_equal(bnp.open_cube(path).F_net.values, values)
    a, b = bnp.open_cube(default), bnp.open_cube(plain)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert int(a.F_net.isnull().sum()) == 0


def test_a_variable_laid_out_otherwise_is_refused_before_any_chunk_is_written(tmp_path):
    """Pre-encoded chunks fit only shuffle-then-deflate float64 chunks of the block shape: anything else is one
    clear line naming the variable, not a file of undecodable chunks."""
    import h5py

    from bnp.cube.store import _direct_targets

    with h5py.File(tmp_path / "f.h5", "w") as h5:
        h5.create_dataset("F_net", shape=(8, 8), dtype="<f8", chunks=(4, 4), compression="gzip")   # no shuffle
        h5.create_dataset("T_ratio", shape=(8, 8), dtype="<f8", chunks=(4, 4), shuffle=True, compression="gzip")
        assert len(_direct_targets(h5, ["T_ratio"], (4, 4))) == 1
        with pytest.raises(RuntimeError, match=r"^F_net: .*filters \[1\]; bnp encodes chunks for <f8, \(4, 4\)"):
            _direct_targets(h5, ["T_ratio", "F_net"], (4, 4))
        with pytest.raises(RuntimeError, match=r"^T_ratio: .*chunks \(4, 4\)"):
            _direct_targets(h5, ["T_ratio"], (2, 4))


def test_derived_ratio_is_a_coordinate_and_provenance_is_complete(tmp_path):
    spec = parse_spec(SPECS["window"])
    cube = bnp.open_cube(bnp.run_study(spec, store=tmp_path))
    assert "mass_ratio" in cube.coords and cube.mass_ratio.dims == ("density_ratio",)
    np.testing.assert_allclose(cube.mass_ratio.values, cube.density_ratio.values * 2.5**3)
    assert float(cube.phi) == 0.5 and cube.phi.attrs["long_name"] == "total volume fraction phi"
    a = cube.attrs
    assert a["spec_text"] == spec.text and a["spec_hash"] == spec.hash and a["Conventions"].startswith("CF")
    for key in ("bnp_version", "model_version", "created", "history", "version_numpy", "version_scipy",
                "version_xarray", "version_dask", "version_netCDF4"):
        assert a[key], key
    enc = cube.F_net.encoding
    assert enc["zlib"] and enc["shuffle"] and enc["dtype"] == np.float64


def test_grid_is_lazy_until_written():
    ds = study_dataset(parse_spec(SPECS["phase"]))
    assert all(isinstance(v.data, da.Array) for v in ds.data_vars.values())
    assert ds.F_net.data.npartitions > 1


def test_chunk_shape_is_even_and_bounded():
    c = chunk_shape((1000, 1000), 10_000)
    assert np.prod(c) <= 10_000 and np.prod(c) > 10_000 / 4 and max(c) <= 2 * min(c)   # bounded, not tiny, even
    c = chunk_shape((3, 400, 50, 50), 131072)
    assert np.prod(c) <= 131072 and c[0] == 3
    assert chunk_shape((10, 10), 1000) == (10, 10)
    assert chunk_shape((100, 100), 50, {0: 100}) == (100, 1)


def test_unchanged_spec_is_found_not_recomputed_and_force_recomputes(tmp_path):
    spec = parse_spec(SPECS["window"])
    messages = []
    p1 = bnp.run_study(spec, store=tmp_path, log=messages.append)
    mtime = p1.stat().st_mtime_ns
    p2 = bnp.run_study(spec, store=tmp_path, log=messages.append)
    assert p1 == p2 and p2.stat().st_mtime_ns == mtime and "not recomputed" in messages[-1]
    time.sleep(0.01)
    p3 = bnp.run_study(spec, store=tmp_path, force=True, log=messages.append)
    assert p3 == p1 and p3.stat().st_mtime_ns != mtime and messages[-1].startswith("computing")


def test_store_from_environment_variable(tmp_path, monkeypatch):
    monkeypatch.setenv("BNP_STORE", str(tmp_path / "envstore"))
    path = bnp.run_study(parse_spec(SPECS["equip"]))
    assert path.parent == tmp_path / "envstore"
    assert bnp.open_cube("equip").F_net.shape == (5, 2, 3)


def test_query_nearest_reports_the_grid_value_used_and_interp_interpolates(tmp_path):
    cube = bnp.open_cube(bnp.run_study(parse_spec(SPECS["window"]), store=tmp_path))
    sub, notes = query(cube, {"e": 0.93, "density_ratio": 1.0}, ["F_net"])
    assert float(sub.e) == 0.95 and "nearest grid value e=0.95" in notes[0]
    rho = float(sub.density_ratio)
    assert float(sub.F_net) == float(bnp.evaluate(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5,
                                                  density_ratio=rho).F_net)
    exact, notes = query(cube, {"e": 0.95}, ["F_net"])
    assert notes == [] and exact.F_net.dims == ("density_ratio",)
    grid = cube.density_ratio.values
    mid = 0.5 * (grid[10] + grid[11])
    interp, _ = query(cube, {"e": 1.0, "density_ratio": mid}, ["F_net"], method="interp")
    assert float(interp.F_net) == pytest.approx(0.5 * float(cube.F_net.sel(e=1.0)[10] + cube.F_net.sel(e=1.0)[11]))
    for sel, method, words in [({"density_ratio": 100.0}, "interp", "outside the grid"),
                               ({"phi": 0.3}, "nearest", "the cube has phi = 0.5 only"),
                               ({"size": 1.0}, "nearest", "size is not an axis")]:
        with pytest.raises(ValueError, match=words):
            query(cube, sel, None, method)


SLOW = """
name = "slow"
[axes]
e = { start = 0.5, stop = 1.0, num = 10 }
phi = { start = 0.05, stop = 0.6, num = 50 }
size_ratio = { start = 1.0, stop = 10.0, num = 50 }
density_ratio = { start = 0.1, stop = 10, num = 60, log = true }
[output]
chunk_points = 20000
"""


def start_run(spec_file, store):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "bnp", "run", str(spec_file), "--store", str(store), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)


def wait_for_partial(store, proc, timeout=60):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if store.is_dir() and any(p.name.endswith(".partial") for p in store.iterdir()):
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.02)
    return False


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT, signal.SIGTERM])
def test_a_killed_write_leaves_nothing_under_the_final_name(tmp_path, sig):
    """Kill `bnp run` while it writes: no cube appears under its name, only the hidden partial file (which
    `bnp ls` does not list); SIGINT/SIGTERM exit with 130 and say how to resume. A rerun completes the cube."""
    spec_file = tmp_path / "slow.toml"
    spec_file.write_text(SLOW)
    store = tmp_path / "store"
    proc = start_run(spec_file, store)
    assert wait_for_partial(store, proc), proc.communicate()
    time.sleep(random.uniform(0.05, 0.5))
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    final = store / parse_spec(SLOW).filename
    assert not final.exists() and cube_files(store) == []
    assert all(p.name.startswith(".") for p in store.iterdir())
    if sig != signal.SIGKILL:
        assert proc.returncode == 130 and b"run the same command again to resume" in err
    done = start_run(spec_file, store)
    out, err = done.communicate(timeout=300)
    assert done.returncode == 0, err
    assert out.decode().strip().splitlines()[-1] == str(final)
    cube = xr.open_dataset(final)
    assert int(cube.F_net.isnull().sum()) == 0
    assert not (store / f".{final.name}.partial").exists()


RESUME = SLOW.replace('name = "slow"', 'name = "resume"').replace("chunk_points = 20000", "chunk_points = 8000")


def wait_for_size(path, size, proc, timeout=120):
    """Wait until ``path`` holds ``size`` bytes (the partial file grows as blocks are written); False if the run
    ended first."""
    t0 = time.time()
    while time.time() - t0 < timeout and proc.poll() is None:
        if path.exists() and path.stat().st_size >= size:
            return True
        time.sleep(0.01)
    return False


def test_resume_after_repeated_sigkill_is_bit_identical_to_an_uninterrupted_run(tmp_path):
    """SIGKILL a real `bnp run` at random moments, three times; each rerun computes only the missing blocks
    (it says how many were done), and the final cube equals an uninterrupted run in every data variable.

    The moments are random fractions of the progress (the partial file's size against the finished cube's), not
    of the clock, so the kills land mid-write however fast the machine is."""
    spec_file = tmp_path / "resume.toml"
    spec_file.write_text(RESUME)
    ref_path = bnp.run_study(parse_spec(RESUME), store=tmp_path / "reference")
    ref = bnp.open_cube(ref_path)
    store = tmp_path / "store"
    partial = store / f".{ref_path.name}.partial"
    resumed, messages, kills = [], [], 0
    env = {**os.environ, "BNP_SYNC_SECONDS": "0.2"}
    for fraction in sorted(random.uniform(0.1, 0.9) for _ in range(3)):
        proc = subprocess.Popen([sys.executable, "-m", "bnp", "run", str(spec_file), "--store", str(store)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        if not wait_for_size(partial, fraction * ref_path.stat().st_size, proc):   # it finished first
            proc.communicate()
            break
        proc.kill()
        kills += 1
        _, err = proc.communicate(timeout=60)
        messages += err.decode().splitlines()
        resumed += [line for line in err.decode().splitlines() if "resuming" in line]
    assert kills >= 1, messages
    assert cube_files(store) == []
    final = subprocess.run([sys.executable, "-m", "bnp", "run", str(spec_file), "--store", str(store)],
                           capture_output=True, text=True, timeout=600, env=env)
    assert final.returncode == 0, final.stderr
    messages += final.stderr.splitlines()
    assert resumed or "resuming an interrupted run" in final.stderr, messages
    assert not [m for m in messages if "starting over" in m], messages
    cube = bnp.open_cube(final.stdout.strip().splitlines()[-1])
    for name in ref.data_vars:
        np.testing.assert_array_equal(cube[name].values, ref[name].values, err_msg=name)


def test_two_runs_of_one_spec_at_once_compute_it_once_and_other_specs_do_not_interfere(tmp_path):
    spec_file = tmp_path / "slow.toml"
    spec_file.write_text(SLOW)
    other = tmp_path / "other.toml"
    other.write_text(SPECS["phase"])
    store = tmp_path / "store"
    cmd = lambda f: subprocess.Popen([sys.executable, "-m", "bnp", "run", str(f), "--store", str(store)],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    a = cmd(spec_file)
    assert wait_for_partial(store, a)
    # hold the first run still (SIGSTOP) until the second has found the cube locked, so that the two overlap
    # however fast the machine computes; the other spec runs meanwhile
    a.send_signal(signal.SIGSTOP)
    try:
        b, c = cmd(spec_file), cmd(other)
        seen = []
        for line in b.stderr:
            seen.append(line)
            if "waiting for it" in line:
                break
    finally:
        a.send_signal(signal.SIGCONT)
    results = [p.communicate(timeout=300) for p in (a, b, c)]
    assert [p.returncode for p in (a, b, c)] == [0, 0, 0], results
    (out_a, err_a), (out_b, err_b), (out_c, _) = results
    err_b = "".join(seen) + err_b
    assert out_a.strip() == out_b.strip()
    assert "computing" in err_a and "waiting for it" in err_b and "not recomputed" in err_b
    assert "computing slow:" not in err_b
    cube = bnp.open_cube(out_c.strip())
    spec = parse_spec(SPECS["phase"])
    assert cube.F_net.shape == spec.shape and int(cube.F_net.isnull().sum()) == 0
    assert len(cube_files(store)) == 2


def test_a_distributed_localcluster_run_equals_the_local_run(tmp_path):
    """Separate worker processes compute the blocks; the client writes the file. Same numbers, bit for bit."""
    distributed = pytest.importorskip("distributed")
    spec = parse_spec(SPECS["phase"])
    local = bnp.open_cube(bnp.run_study(spec, store=tmp_path / "local"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster:
        remote_path = bnp.run_study(spec, store=tmp_path / "remote", scheduler=cluster.scheduler_address)
    remote = bnp.open_cube(remote_path)
    for name in local.data_vars:
        np.testing.assert_array_equal(local[name].values, remote[name].values, err_msg=name)
