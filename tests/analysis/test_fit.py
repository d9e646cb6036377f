"""Fitting: parameter recovery from SYNTHETIC tables (tests/analysis/synthetic.py: made from bnp at known
parameters with seeded Gaussian noise; not experimental data), coverage of the profile-likelihood intervals,
identifiability, regime likelihood, outputs, and bad input."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import bnp
from bnp.analysis.fit import LEVELS, check_free, fit, fit_text, parse_free, write_fit
from bnp.validation import ParameterError

sys.path.insert(0, str(Path(__file__).parent))
from synthetic import noisy, write_table  # noqa: E402

TRACER = {"phi": 0.5, "phi_ratio": 1e-8}
SHAKING = {"Gamma": 5.0, "amplitude_ratio": 0.01, "bed_height": 10.0}
MASS = np.geomspace(0.5, 50, 12)
DENSITY = np.geomspace(2, 20, 15)


def t_ratio(folder, rel, seed, e=0.93, name="tr"):
    """T_ratio at 12 mass ratios, r_l/r_s = 2, e = 0.93 (the issue's example)."""
    T = bnp.evaluate(e=e, size_ratio=2.0, mass_ratio=MASS, **TRACER).T_ratio.values
    obs, sig = noisy(T, rel, np.random.default_rng(seed)) if rel else (T, 0.02 * T)
    return write_table(folder, name, {"mass_ratio": MASS}, {"T_ratio": obs}, errors={"T_ratio": sig},
                       conditions={**TRACER, "size_ratio": 2.0})


def rise_times(folder, rel, seed, e=0.9, drag=0.25, name="rt"):
    """Rise times at 15 density ratios (rising branch at r_l/r_s = 2.5), e and drag_prefactor to be fitted."""
    tau = bnp.evaluate(e=e, drag_prefactor=drag, size_ratio=2.5, density_ratio=DENSITY, **TRACER,
                       **SHAKING).rise_time.values
    obs, sig = noisy(tau, rel, np.random.default_rng(seed)) if rel else (tau, 0.03 * tau)
    return write_table(folder, name, {"density_ratio": DENSITY}, {"rise_time": obs}, errors={"rise_time": sig},
                       conditions={**TRACER, "size_ratio": 2.5, **SHAKING})


def test_without_noise_the_fit_returns_the_truth(tmp_path):
    r = fit(t_ratio(tmp_path, 0, 0), {"e": (0.5, 1.0)})
    assert abs(r.parameters["e"]["value"] - 0.93) < 1e-6 and r.chi2 < 1e-10
    r = fit(rise_times(tmp_path, 0, 0), {"e": (0.5, 0.99), "drag_prefactor": (0.05, 1.0)})
    assert abs(r.parameters["e"]["value"] - 0.9) < 1e-6
    assert abs(r.parameters["drag_prefactor"]["value"] - 0.25) < 1e-6


@pytest.mark.parametrize("case", ["T_ratio: e", "rise_time: e, drag_prefactor"])
def test_the_95_percent_interval_covers_the_truth_in_at_least_44_of_50_seeds(tmp_path, case):
    covered = {}
    for seed in range(50):
        if case.startswith("T_ratio"):
            r = fit(t_ratio(tmp_path, 0.02, seed), {"e": (0.5, 1.0)})
            truth = {"e": 0.93}
        else:
            r = fit(rise_times(tmp_path, 0.05, seed), {"e": (0.5, 0.99), "drag_prefactor": (0.05, 1.0)})
            truth = {"e": 0.9, "drag_prefactor": 0.25}
        for name, value in truth.items():
            lo, hi = r.parameters[name]["ci95"]
            assert lo <= r.parameters[name]["ci68"][0] <= r.parameters[name]["value"] <= r.parameters[name]["ci68"][1] <= hi
            covered.setdefault(name, []).append(lo <= value <= hi)
    for name, hits in covered.items():
        assert sum(hits) >= 44, f"{name}: the 95 % interval covered the truth in {sum(hits)} of 50 seeds"


def test_profile_intervals_are_where_the_profile_rises_by_1_and_3_84(tmp_path):
    r = fit(rise_times(tmp_path, 0.05, 7), {"e": (0.5, 0.99), "drag_prefactor": (0.05, 1.0)})
    from bnp.analysis.fit import Objective
    from bnp.analysis.measurements import load_measurements, resolve

    free = {"e": (0.5, 0.99), "drag_prefactor": (0.05, 1.0)}
    obj = Objective(resolve(load_measurements(tmp_path / "rt.csv"), None, free), free)
    from scipy.optimize import minimize_scalar

    for level, target in LEVELS.items():
        for end in r.parameters["e"][level]:            # re-optimise drag at fixed e independently
            best = minimize_scalar(lambda d: obj.chi2(obj.scaled({"e": end, "drag_prefactor": d})),
                                   bounds=(0.05, 1.0), method="bounded", options={"xatol": 1e-10})
            assert best.fun - r.chi2 == pytest.approx(target, abs=2e-3)
    assert r.correlation[0, 1] < -0.5                    # a larger e needs a smaller drag for the same times


def test_a_parameter_the_data_do_not_constrain_is_reported_as_not_constrained(tmp_path):
    """drag_prefactor does not enter eq. (Gratio): T_ratio data cannot constrain it."""
    r = fit(t_ratio(tmp_path, 0.02, 1), {"e": (0.5, 1.0), "drag_prefactor": (0.1, 1.0)})
    d = r.parameters["drag_prefactor"]
    assert not d["constrained"] and not d["constrained_below"] and not d["constrained_above"]
    assert d["ci95"] == [0.1, 1.0] and d["ci68"] == [0.1, 1.0] and math.isinf(d["stderr"])
    assert r.parameters["e"]["constrained"]
    assert "drag_prefactor: not constrained; every value in [0.1, 1] fits" in fit_text(r)


def test_an_interval_that_reaches_a_bound_is_not_constrained_on_that_side(tmp_path):
    r = fit(t_ratio(tmp_path, 0.02, 2), {"e": (0.932, 1.0)})      # truth 0.93 lies below the bounds
    e = r.parameters["e"]
    assert e["value"] == pytest.approx(0.932, abs=1e-9) and not e["constrained_below"] and e["constrained_above"]
    assert e["ci95"][0] == 0.932


def test_regime_observations_alone_constrain_e(tmp_path):
    rng = np.random.default_rng(5)
    S = rng.uniform(1.2, 4, 80)
    R = np.exp(rng.uniform(np.log(0.2), np.log(5), 80))
    reg = bnp.evaluate(e=0.9, size_ratio=S, density_ratio=R, **TRACER).regime.values
    path = write_table(tmp_path, "reg", {"size_ratio": S, "density_ratio": R},
                       {"regime": np.where(reg > 0, "rises", "sinks")}, conditions=TRACER,
                       uncertainty={"regime": ("relative", 0.05)})
    r = fit(path, {"e": (0.5, 1.0)})
    e = r.parameters["e"]
    assert e["constrained"] and e["ci95"][0] <= 0.9 <= e["ci95"][1] and e["ci95"][1] - e["ci95"][0] < 0.1
    assert r.n_regime == 80 and r.n_numeric == 0 and r.regime_m2lnL == r.chi2


def test_mixed_tables_combine_numbers_and_regimes(tmp_path):
    T = bnp.evaluate(e=0.93, size_ratio=2.0, mass_ratio=MASS, **TRACER)
    words = np.where(T.regime.values > 0, "rises", "sinks")
    path = write_table(tmp_path, "mix", {"mass_ratio": MASS}, {"T_ratio": T.T_ratio.values, "regime": words},
                       errors={"T_ratio": 0.02 * T.T_ratio.values}, conditions={**TRACER, "size_ratio": 2.0},
                       uncertainty={"regime": ("relative", 0.05)})
    r = fit(path, {"e": (0.5, 1.0)})
    assert r.n_numeric == 12 and r.n_regime == 12 and abs(r.parameters["e"]["value"] - 0.93) < 1e-4
    assert r.chi2 == pytest.approx(r.chi2_numeric + r.regime_m2lnL)


def test_fit_json_and_netcdf_hold_values_intervals_profiles_and_units(tmp_path):
    r = fit(rise_times(tmp_path, 0.05, 3), {"e": (0.5, 0.99), "drag_prefactor": (0.05, 1.0)})
    record = json.loads(write_fit(r, tmp_path / "FIT.json").read_text())
    e = record["parameters"]["e"]
    assert set(e) >= {"value", "ci68", "ci95", "stderr", "constrained"} and record["dof"] == len(DENSITY) - 2
    assert record["chi2"] == pytest.approx(r.chi2) and len(record["residuals"]) == len(DENSITY)
    ds = xr.open_dataset(write_fit(r, tmp_path / "FIT.nc"))
    assert ds.value.sel(parameter="e") == pytest.approx(e["value"]) and ds.correlation.shape == (2, 2)
    assert ds.profile_e.attrs["units"] == "1" and ds.profile_e_delta_chi2.min() == 0
    assert list(ds.units.values) == ["1", "1"] and ds.attrs["dof"] == len(DENSITY) - 2
    with pytest.raises(ParameterError, match="allowed FILE.json or FILE.nc"):
        write_fit(r, tmp_path / "FIT.txt")


@pytest.mark.parametrize("items, words", [
    (["rho=0:1"], "not a model input"),
    (["e=0.9:0.5"], "allowed LO < HI"),
    (["e=0.5:1.5"], "0 <= e <= 1"),
    (["phi=0:0.5"], "0 < phi < 1"),
    (["e=0.5"], "allowed NAME=LO:HI"),
    (["e=a:b"], "must be numbers"),
    (["e=0.5:1", "e=0.6:1"], "given twice"),
])
def test_bad_free_parameters_are_refused_in_one_line(items, words):
    with pytest.raises(ParameterError, match=words):
        parse_free(items)


def test_a_parameter_both_free_and_fixed_by_the_table_or_assumed_is_refused(tmp_path):
    path = t_ratio(tmp_path, 0, 0)
    with pytest.raises(ParameterError, match=r"both free and fixed by the table \(\[conditions\] phi"):
        fit(path, {"e": (0.5, 1), "phi": (0.1, 0.6)})
    with pytest.raises(ParameterError, match="both free and assumed"):
        fit(path, {"e": (0.5, 1)}, {"e": 0.9})
    with pytest.raises(ParameterError, match="no free parameter"):
        check_free({})


@pytest.mark.parametrize("argv, words", [
    (["--free", "rho=0:1"], "bnp fit: --free rho: not a model input"),
    (["--free", "e=1:0.5"], "bnp fit: --free e=1:0.5: allowed LO < HI"),
    (["--free", "e=0.5:1", "--free", "phi=0.1:0.6"], "bnp fit: --free phi: both free and fixed by the table"),
    (["--free", "drag_prefactor=0.1:1"], "bnp fit: --assume: "),
    (["--free", "e=0.5:1", "-o", "FIT.txt"], "bnp fit: -o FIT.txt: allowed FILE.json or FILE.nc"),
    (["--free", "e=0.5:1", "--plot", "F.pdf"], "bnp fit: --plot F.pdf: allowed FILE.png or FILE.html"),
])
def test_bnp_fit_bad_input_one_line_exit_2_nothing_written(tmp_path, argv, words):
    path = t_ratio(tmp_path, 0, 0)
    before = sorted(p.name for p in tmp_path.iterdir())
    cmd = ["bnp", "fit", str(path), *argv] + ([] if "-o" in argv else ["-o", str(tmp_path / "F.json")])
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith(words), r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_bnp_fit_prints_writes_and_plots(tmp_path):
    path = rise_times(tmp_path, 0.05, 11)
    r = subprocess.run(["bnp", "fit", str(path), "--free", "e=0.5:0.99", "--free", "drag_prefactor=0.05:1",
                        "-o", str(tmp_path / "FIT.json"), "--plot", str(tmp_path / "fit.png")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "95 %: [" in r.stdout and "chi2 = " in r.stdout and "correlation: e-drag_prefactor" in r.stdout
    assert json.loads((tmp_path / "FIT.json").read_text())["parameters"]["e"]["constrained"] is True
    assert (tmp_path / "fit.png").stat().st_size > 20_000
