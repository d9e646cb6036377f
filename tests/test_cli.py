"""The bnp command line: what a user types and reads."""

import subprocess
from pathlib import Path
import sys

import pytest
import xarray as xr

from bnp.cli import main

SPEC = """
name = "cli-study"
title = "A small study for the command line"
[axes]
e = [0.9, 0.95]
phi = 0.5
size_ratio = [2.0, 2.5, 3.0]
density_ratio = { start = 0.1, stop = 10, num = 9, log = true }
"""


@pytest.fixture
def spec_file(tmp_path):
    p = tmp_path / "study.toml"
    p.write_text(SPEC)
    return p


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_run_prints_the_cube_path_last_and_says_when_it_reuses_it(capsys, spec_file, tmp_path):
    store = tmp_path / "store"
    code, out, err = run(capsys, "run", spec_file, "--store", store)
    assert code == 0 and out.strip().splitlines()[-1].endswith(".nc") and "computing cli-study: 54 points" in err
    path = out.strip().splitlines()[-1]
    code, out, err = run(capsys, "run", spec_file, "--store", store)
    assert code == 0 and out.strip() == path and "not recomputed" in err
    code, out, err = run(capsys, "run", spec_file, "--store", store, "--force", "--quiet")
    assert code == 0 and out.strip() == path and err == ""


def test_run_without_a_spec_runs_the_embedded_default(capsys, tmp_path):
    code, out, err = run(capsys, "run", "--store", tmp_path)
    assert code == 0 and "reverse-buoyancy" in out
    ds = xr.open_dataset(out.strip())
    assert ds.F_net.dims == ("e", "density_ratio")


def test_a_bad_spec_gives_one_line_per_problem_and_exit_2(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.replace("e = [0.9, 0.95]", "e = [0.95, 0.9, 1.2]").replace("phi = 0.5", "phi = 0")
                   + "\n[model]\ntemperature = 'hot'\n")
    code, out, err = run(capsys, "run", bad, "--store", tmp_path)
    lines = err.strip().splitlines()
    assert code == 2 and out == "" and len(lines) == 4 and "Traceback" not in err
    assert all(line.startswith(f"bnp run: {bad}: ") for line in lines)
    code, out, err = run(capsys, "run", tmp_path / "missing.toml")
    assert code == 2 and "no such file" in err


def test_ls_show_and_query(capsys, spec_file, tmp_path):
    store = tmp_path / "store"
    run(capsys, "run", spec_file, "--store", store)
    code, out, _ = run(capsys, "ls", "--store", store)
    assert code == 0 and "cli-study" in out and "e:2 x size_ratio:3 x density_ratio:9" in out
    code, out, _ = run(capsys, "show", "cli-study", "--store", store)
    assert code == 0 and "provenance:" in out and "spec_hash" in out and 'name = "cli-study"' in out
    code, out, err = run(capsys, "query", "cli-study", "--store", store, "--sel", "e=0.92", "--sel", "size_ratio=2.5",
                         "--var", "F_net", "regime")
    assert code == 0 and "nearest grid value e=0.9" in err and "F_net" in out and len(out.splitlines()) == 10
    csv = tmp_path / "q.csv"
    code, out, _ = run(capsys, "query", "cli-study", "--store", store, "--sel", "e=0.95", "--format", "csv", "-o", csv)
    assert code == 0 and csv.read_text().startswith("size_ratio,density_ratio,") and len(csv.read_text().splitlines()) == 28
    nc = tmp_path / "q.nc"
    code, _, _ = run(capsys, "query", "cli-study", "--store", store, "--sel", "size_ratio=3", "--format", "netcdf", "-o", nc)
    assert code == 0 and xr.open_dataset(nc).F_net.dims == ("e", "density_ratio")


@pytest.mark.parametrize("argv, words", [
    (["query", "nothing-here"], "no study of that name"),
    (["query", "cli-study", "--sel", "e"], "allowed NAME=VALUE"),
    (["query", "cli-study", "--sel", "e=high"], "'high' is not a number"),
    (["query", "cli-study", "--sel", "temperature=1"], "temperature is not an axis"),
    (["query", "cli-study", "--var", "F_nett"], "--var F_nett: not a variable"),
    (["query", "cli-study", "--sel", "e=2", "--method", "interp"], "outside the grid"),
    (["query", "cli-study", "--format", "netcdf"], "--format netcdf needs -o FILE"),
    (["point", "--phi", "1.5"], "phi = 1.5 is outside the allowed range 0 < phi < 1"),
])
def test_bad_command_line_input_is_one_line_and_exit_2(capsys, spec_file, tmp_path, argv, words):
    store = tmp_path / "store"
    run(capsys, "run", spec_file, "--store", store)
    code, out, err = run(capsys, *argv, *(["--store", store] if argv[0] == "query" else []))
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_python_m_bnp_works(tmp_path):
    r = subprocess.run([sys.executable, "-m", "bnp", "point", "--mass-ratio", "10", "--size-ratio", "2.5"],
                       capture_output=True, text=True, check=True)
    assert "F_net" in r.stdout and "m_s g" in r.stdout


@pytest.mark.parametrize("argv, words", [
    (["point", "--e", "1.5"], "bnp point: --e: e = 1.5 is outside the allowed range 0 <= e <= 1"),
    (["point", "--density-ratio", "1", "--mass-ratio", "10"], "bnp point: --density-ratio, --mass-ratio: both given"),
    (["compare", "data/literature-thresholds.csv"], "bnp compare: --assume e, phi, phi_ratio: "),
    (["compare", "data/literature-thresholds.csv", "--assume", "e=2,phi=0.5,phi_ratio=1e-8"],
     "bnp compare: --assume e: e = 2.0 is outside the allowed range"),
])
def test_library_errors_are_shown_under_the_option_that_set_the_parameter(capsys, argv, words):
    root = Path(__file__).resolve().parents[1]
    argv = [str(root / a) if a.startswith("data/") else a for a in argv]
    code, out, err = run(capsys, *argv)
    assert code == 2 and err.startswith(words) and len(err.strip().splitlines()) == 1, err
