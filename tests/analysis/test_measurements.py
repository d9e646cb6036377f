"""Measurement tables: validation, quantitative comparison with the model or a cube, the regime score, bnp data.

Every table here is SYNTHETIC (tests/analysis/synthetic.py): made from bnp at known parameters, never data."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import bnp
from bnp.analysis.measurements import (Z_CAP, compare_measurements, comparison_text, load_measurements,
                                       regime_scores, resolve, template, write_comparison)
from bnp.analysis.observations import load_table
from bnp.analysis.tables import TableError
from bnp.cli import main
from bnp.validation import ParameterError

sys.path.insert(0, str(Path(__file__).parent))
from synthetic import CITATION, noisy, write_table  # noqa: E402

TRACER = {"phi": 0.5, "phi_ratio": 1e-8}


def t_ratio_table(folder, e=0.93, rel=0.0, seed=0, name="tr"):
    m = np.geomspace(0.5, 50, 12)
    T = bnp.evaluate(e=e, size_ratio=2.0, mass_ratio=m, **TRACER).T_ratio.values
    obs, sig = noisy(T, rel, np.random.default_rng(seed)) if rel else (T, 0.01 * T)
    return write_table(folder, name, {"mass_ratio": m}, {"T_ratio": obs}, errors={"T_ratio": sig},
                       conditions={**TRACER, "size_ratio": 2.0})


def test_a_synthetic_table_loads_and_says_it_is_synthetic(tmp_path):
    t = load_table(t_ratio_table(tmp_path))
    assert t.kind == "measurement" and t.n == 12 and t.source["citation"] == CITATION
    assert [s.name for s in t.series] == ["T_ratio"] and len(t.series[0].rows) == 12


def test_at_the_true_parameters_every_residual_is_zero_and_predictions_are_the_model_at_each_row(tmp_path):
    cmp = compare_measurements(t_ratio_table(tmp_path), {"e": 0.93})
    assert cmp.summary["T_ratio"]["chi2"] < 1e-20 and cmp.summary["T_ratio"]["N"] == 12
    for r in cmp.rows:                                     # vectorised over rows == one point at a time
        one = bnp.evaluate(e=0.93, size_ratio=2.0, mass_ratio=r["mass_ratio"], **TRACER)
        assert r["predicted"] == pytest.approx(float(one.T_ratio), rel=1e-14)
    assert "e = 0.93 assumed" in comparison_text(cmp)


def test_the_comparison_counts_chi2_and_the_relative_error(tmp_path):
    path = write_table(tmp_path, "two", {"mass_ratio": [1.0, 10.0]}, {"T_ratio": [1.0, 2.0]},
                       errors={"T_ratio": [0.1, 0.2]}, conditions={**TRACER, "size_ratio": 2.0, "e": 0.9})
    cmp = compare_measurements(path)
    pred = bnp.evaluate(e=0.9, size_ratio=2.0, mass_ratio=np.array([1.0, 10.0]), **TRACER).T_ratio.values
    norm = (pred - [1.0, 2.0]) / [0.1, 0.2]
    assert cmp.summary["T_ratio"]["chi2"] == pytest.approx(np.sum(norm ** 2), rel=1e-12)
    rel = (pred - [1.0, 2.0]) / [1.0, 2.0]
    assert cmp.summary["T_ratio"]["rms_relative_error"] == pytest.approx(np.sqrt(np.mean(rel ** 2)), rel=1e-12)
    assert [r["normalised_residual"] for r in cmp.rows] == pytest.approx(norm, rel=1e-12)


def test_uncertainty_rules_relative_and_absolute_and_per_row_columns(tmp_path):
    base = dict(conditions={**TRACER, "size_ratio": 2.0, "e": 0.9})
    rel = load_measurements(write_table(tmp_path, "a", {"mass_ratio": [1.0, 4.0]}, {"T_ratio": [1.0, 2.0]},
                                        uncertainty={"T_ratio": ("relative", 0.05)}, **base))
    assert rel.series[0].sigma.tolist() == pytest.approx([0.05, 0.1])
    ab = load_measurements(write_table(tmp_path, "b", {"mass_ratio": [1.0, 4.0]}, {"T_ratio": [1.0, 2.0]},
                                       uncertainty={"T_ratio": ("absolute", 0.03)}, **base))
    assert ab.series[0].sigma.tolist() == pytest.approx([0.03, 0.03])
    mixed = load_measurements(write_table(tmp_path, "c", {"mass_ratio": [1.0, 4.0]}, {"T_ratio": [1.0, 2.0]},
                                          errors={"T_ratio": [0.2, math.nan]},
                                          uncertainty={"T_ratio": ("absolute", 0.03)}, **base))
    assert mixed.series[0].sigma.tolist() == pytest.approx([0.2, 0.03])


def bad_table(tmp_path):
    (tmp_path / "bad.csv").write_text(
        "id,mass_ratio,size_ratio,T_ratio,T_ratio_err,rise_time,colour,regime,u_rel_err\n"
        "a,1,2,1.0,0.1,3,red,rises,\n"
        "a,-1,2,oops,0,,blue,floats,\n"
        "c,2,2,1.1,,,green,,\n")
    (tmp_path / "bad.toml").write_text(
        'kind = "measurement"\ntitle = "bad"\n[source]\ncitation = "SYNTHETIC test"\ndoi = ""\n'
        'obtained = "made up to be wrong"\n[columns]\n'
        'id = { units = "", description = "x" }\nmass_ratio = { units = "1", description = "x" }\n'
        'size_ratio = { units = "1", description = "x" }\nT_ratio = { units = "1", description = "x" }\n'
        'T_ratio_err = { units = "1", description = "x" }\nrise_time = { units = "s", description = "x" }\n'
        'regime = { units = "", description = "x" }\n'
        '[conditions]\nphi = 1.5\nGamma = "strong"\n[uncertainty]\nF_net = { relative = 0.1 }\n')
    return tmp_path / "bad.csv"


BAD_TABLE_PROBLEMS = ("column colour: not a model input or variable",
                  "column u_rel_err: the uncertainty of u_rel, which is not a column",
                  "columns.rise_time.units: found 's'; allowed 'cycles'",
                  "conditions.phi: found 1.5; allowed a number, 0 < phi < 1",
                  "conditions.Gamma: found 'strong'",
                  "uncertainty.F_net: not a measured column",
                  "row 3:id: 'a' used twice", "row 3:mass_ratio: found '-1'", "row 3:T_ratio: found 'oops'",
                  "row 3:T_ratio_err: found '0'; allowed a finite standard uncertainty > 0",
                  "row 3:regime: found 'floats'; allowed rises, sinks",
                  "row 4:T_ratio: no uncertainty", "row 2:rise_time: no uncertainty",
                      "row 2:regime: no uncertainty")


def test_a_bad_table_reports_every_problem_one_line_each(tmp_path):
    with pytest.raises(TableError) as info:
        load_measurements(bad_table(tmp_path))
    text = "\n".join(info.value.problems)
    for words in BAD_TABLE_PROBLEMS:
        assert words in text, f"{words!r} not in:\n{text}"
    assert all(line.startswith(str(tmp_path)) for line in info.value.problems)


def test_bnp_data_check_reports_every_problem_and_exits_2_without_computing(tmp_path, capsys):
    assert main(["data", "check", str(bad_table(tmp_path))]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) >= len(BAD_TABLE_PROBLEMS) and all(line.startswith("bnp data: ") for line in err)
    assert main(["data", "check", str(t_ratio_table(tmp_path))]) == 0
    out = capsys.readouterr().out
    assert "OK, 12 rows; measured: T_ratio (12)" in out and "not given by the table (assume or fit them): e" in out


def test_bnp_data_new_writes_a_commented_template_that_check_then_reads(tmp_path, capsys):
    assert main(["data", "new", "mine", "--dir", str(tmp_path / "d")]) == 0
    csv, toml = tmp_path / "d" / "mine.csv", tmp_path / "d" / "mine.toml"
    assert csv.is_file() and toml.read_text().count("#") > 20
    assert main(["data", "new", "mine", "--dir", str(tmp_path / "d")]) == 2       # never overwrites
    assert "exists" in capsys.readouterr().err
    assert main(["data", "check", str(csv)]) == 2                                  # empty: says what is missing
    err = capsys.readouterr().err
    assert "source.citation: missing" in err and "no rows" in err
    text = toml.read_text().replace('citation = ""', 'citation = "SYNTHETIC: a test of the template"') \
        .replace('obtained = ""', 'obtained = "written by a test"')
    toml.write_text(text)
    csv.write_text(csv.read_text() + "a,2.5,10,1.8,0.1,rises,\n")
    assert main(["data", "check", str(csv)]) == 0, capsys.readouterr().err
    assert "measured: T_ratio (1), regime (1)" in capsys.readouterr().out
    with pytest.raises(ParameterError):
        template("../escape", tmp_path)


def test_assumptions_refuse_what_the_table_gives_and_name_what_is_missing(tmp_path):
    path = t_ratio_table(tmp_path)
    with pytest.raises(ParameterError, match=r"does not give e; assume it"):
        compare_measurements(path)
    with pytest.raises(ParameterError, match=r"phi'?: fixed by the table \(\[conditions\] phi"):
        compare_measurements(path, {"e": 0.9, "phi": 0.4})
    with pytest.raises(ParameterError, match="one number per name"):
        compare_measurements(path, {"e": [0.9, 0.95]})
    with pytest.raises(ParameterError, match="outside the model's domain"):
        compare_measurements(path, {"e": 1.5})


def test_shaking_inputs_are_required_where_the_measured_variable_depends_on_them(tmp_path):
    path = write_table(tmp_path, "rt", {"density_ratio": [3.0, 5.0]}, {"rise_time": [1.0, 0.5]},
                       uncertainty={"rise_time": ("relative", 0.1)}, conditions={**TRACER, "size_ratio": 2.5})
    with pytest.raises(ParameterError) as info:
        compare_measurements(path, {"e": 0.9})
    assert "bed_height, amplitude_ratio, Gamma" in str(info.value)
    cmp = compare_measurements(path, {"e": 0.9, "Gamma": 5, "bed_height": 10, "amplitude_ratio": 0.01})
    assert any("drag_prefactor = 0.25 (bnp's default" in n for n in cmp.notes)


def test_regime_rows_give_accuracy_confusion_and_the_signed_distance_to_the_threshold(tmp_path):
    """At r_l/r_s = 2.5, e = 0.95 the window is R_rho1 = 0.6416 < rho < R_rho2 = 1.601 (Fig. 4)."""
    path = write_table(tmp_path, "reg", {"density_ratio": [0.3, 1.0, 1.0, 5.0]},
                       {"regime": ["rises", "sinks", "rises", "sinks"]},
                       uncertainty={"regime": ("relative", 0.1)}, conditions={**TRACER, "size_ratio": 2.5, "e": 0.95})
    cmp = compare_measurements(path)
    s = cmp.summary["regime"]
    assert s["N"] == 4 and s["correct"] == 2 and s["accuracy"] == 0.5
    assert s["confusion"] == {"rises": {"rises": 1, "sinks": 1, "threshold": 0},
                              "sinks": {"rises": 1, "sinks": 1, "threshold": 0}}
    thr = bnp.exact_thresholds(e=0.95, size_ratio=2.5, **TRACER)
    r1, r2 = float(thr.R_rho1), float(thr.R_rho2)
    z = [r["normalised_residual"] for r in cmp.rows]
    expect = [math.log(r1 / 0.3) / 0.1, min(math.log(1 / r1), math.log(r2)) / 0.1,
              -min(math.log(1 / r1), math.log(r2)) / 0.1, -math.log(5.0 / r2) / 0.1]
    assert z == pytest.approx(expect, rel=1e-10)


def test_a_misclassified_row_without_any_threshold_gets_the_capped_score(tmp_path):
    """Above the critical size ratio no RBNP window exists: the intruder rises at every density ratio."""
    assert 20.0 > bnp.critical_size_ratio(0.95, 0.5, 1e-8)
    path = write_table(tmp_path, "far", {"density_ratio": [1.0]}, {"regime": ["sinks"]},
                       uncertainty={"regime": ("relative", 0.1)}, conditions={**TRACER, "size_ratio": 20.0, "e": 0.95})
    table = load_measurements(path)
    setup = resolve(table)
    z = regime_scores(setup, setup.evaluate(), table.series[0])
    assert z.tolist() == [-Z_CAP]


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    store = tmp_path_factory.mktemp("store")
    spec = bnp.cube.spec.parse_spec("""
name = "cmp-cube"
[axes]
e = [0.9, 0.95]
phi = 0.5
size_ratio = 2.0
mass_ratio = { start = 0.4, stop = 60, num = 400, log = true }
""")
    return bnp.open_cube(bnp.run_study(spec, store=store, progress=False)).load()


def test_predictions_from_a_cube_interpolate_and_say_so(tmp_path, cube):
    path = t_ratio_table(tmp_path, e=0.92)
    model = compare_measurements(path, {"e": 0.92})
    from_cube = compare_measurements(path, {"e": 0.92}, cube=cube)
    assert "cube cmp-cube" in from_cube.predictions and "interpolated linearly along e, mass_ratio" in \
        from_cube.predictions
    pred = lambda cmp: np.array([r["predicted"] for r in cmp.rows])
    at = lambda e: pred(compare_measurements(path, {"e": e}))
    linear_in_e = 0.6 * at(0.9) + 0.4 * at(0.95)                 # e = 0.92 between the cube's 0.9 and 0.95
    assert np.max(np.abs(pred(from_cube) / linear_in_e - 1)) < 2e-4       # (400 log points along m_l/m_s)
    assert np.max(np.abs(pred(from_cube) / pred(model) - 1)) > 1e-3       # not the model itself: the cube's grid


def test_a_cube_refuses_to_extrapolate_and_refuses_other_conditions(tmp_path, cube):
    with pytest.raises(ParameterError, match=r"e: rows 2, 3, 4, 5, 6 ... lie outside the cube's axis 0.9 to 0.95"):
        compare_measurements(t_ratio_table(tmp_path), {"e": 0.99}, cube=cube)
    other = write_table(tmp_path, "phi", {"mass_ratio": [2.0]}, {"T_ratio": [1.0]}, errors={"T_ratio": [0.1]},
                        conditions={"phi": 0.4, "phi_ratio": 1e-8, "size_ratio": 2.0, "e": 0.92})
    with pytest.raises(ParameterError, match="phi: the cube holds it at 0.5; the table gives 0.4"):
        compare_measurements(other, cube=cube)


def test_the_comparison_is_written_as_csv_or_netcdf_with_units(tmp_path):
    cmp = compare_measurements(t_ratio_table(tmp_path), {"e": 0.93})
    write_comparison(cmp, tmp_path / "c.csv")
    assert (tmp_path / "c.csv").read_text().splitlines()[0].startswith("id,line,variable,units,observed")
    ds = xr.open_dataset(write_comparison(cmp, tmp_path / "c.nc"))
    assert ds.sizes["measurement"] == 12 and ds.mass_ratio.attrs["units"] == "1"
    assert ds.attrs["T_ratio_N"] == 12 and not list(tmp_path.glob(".*partial"))


def test_bnp_compare_on_a_measurement_table_prints_writes_and_plots(tmp_path):
    path = t_ratio_table(tmp_path, rel=0.02, seed=3)
    r = subprocess.run(["bnp", "compare", str(path), "--assume", "e=0.93", "-o", str(tmp_path / "c.csv"),
                        "--plot", str(tmp_path / "c.png")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "T_ratio" in r.stdout and "chi2/N" in r.stdout and (tmp_path / "c.png").stat().st_size > 10_000



def test_outputs_are_checked_before_anything_is_computed(tmp_path, capsys):
    path = t_ratio_table(tmp_path)
    before = path.read_text()
    assert main(["compare", str(path), "--assume", "e=0.9", "-o", str(path)]) == 2
    assert "that is the table itself" in capsys.readouterr().err and path.read_text() == before
    (tmp_path / "folder.csv").mkdir()
    assert main(["compare", str(path), "--assume", "e=0.9", "-o", str(tmp_path / "folder.csv")]) == 2
    assert "a folder; allowed a file name" in capsys.readouterr().err
    assert main(["compare", str(path), "--assume", "e=0.9", "-o", str(tmp_path / "new" / "c.nc")]) == 0
    assert (tmp_path / "new" / "c.nc").is_file()
    (tmp_path / "junk.nc").write_text("not netCDF")
    assert main(["compare", str(path), "--assume", "e=0.9", "--cube", str(tmp_path / "junk.nc")]) == 2
    assert "--cube" in capsys.readouterr().err and main(["data", "check", str(tmp_path / "none.csv")]) == 2
    assert "none.csv: no such file" in capsys.readouterr().err
    assert main(["compare", str(path), "--assume", "e=0.9", "--assume", "e=0.8"]) == 2
    assert "given twice" in capsys.readouterr().err


def test_cells_that_do_not_match_the_header_and_foreign_separators_are_named(tmp_path):
    path = t_ratio_table(tmp_path)
    lines = path.read_text().splitlines()
    path.write_text("\ufeff" + "\n".join([lines[0], "# a comment line", lines[1] + ",99", lines[2]]) + "\n")
    with pytest.raises(TableError) as info:
        load_measurements(path)
    width = len(lines[0].split(","))
    assert [p.split(": ", 1)[1] for p in info.value.problems] == \
        [f"{width + 1} cells; the header has {width} (a decimal comma, or a missing or extra separator?)"]
    path.write_text(lines[0].replace(",", ";") + "\n" + lines[1].replace(",", ";") + "\n")
    with pytest.raises(TableError, match="looks separated by semicolons"):
        load_measurements(path)


def test_an_assumption_fills_the_empty_cells_of_a_column_and_data_check_says_it_is_needed(tmp_path, capsys):
    path = write_table(tmp_path, "part", {"mass_ratio": [1.0, 2.0], "e": [0.9, math.nan]},
                       {"T_ratio": [1.0, 1.1]}, errors={"T_ratio": [0.1, 0.1]},
                       conditions={**TRACER, "size_ratio": 2.0})
    assert main(["data", "check", str(path)]) == 0
    assert "(assume or fit them): e" in capsys.readouterr().out
    with pytest.raises(TableError, match=r"row 3:e: empty"):
        compare_measurements(path)
    cmp = compare_measurements(path, {"e": 0.95})
    assert [r["e"] for r in cmp.rows] == [0.9, 0.95] and "e = 0.95 assumed in the 1 rows" in cmp.notes[0]
    with pytest.raises(ParameterError, match="both free and fixed by the table"):
        bnp.fit(path, {"e": (0.5, 1.0)})
    assert "Gamma" not in cmp.rows[0] and "drag_prefactor" not in cmp.rows[0]     # not used by T_ratio
