"""Observation tables and bnp compare: validation, every observation kind, verdicts computed from the model."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import bnp

from bnp.cli import main
from bnp.analysis.compare import compare, parse_assumptions, summary
from bnp.analysis.observations import TableError, load_table

ROOT = Path(__file__).resolve().parents[2]
TRACER = {"e": [0.95], "phi": [0.5], "phi_ratio": [1e-8]}


def table(tmp_path, kind, header, rows, columns=None, source=True):
    csv = tmp_path / "t.csv"
    csv.write_text(header + "\n" + "\n".join(rows) + "\n")
    cols = columns if columns is not None else header.split(",")
    meta = [f'kind = "{kind}"', 'title = "test"']
    if source:
        meta += ["[source]", 'citation = "a test"', 'doi = ""', 'obtained = "made up for a test of the format"']
    meta += ["[columns]"] + [f'{c} = {{ units = "1", description = "{c}" }}' for c in cols]
    (tmp_path / "t.toml").write_text("\n".join(meta) + "\n")
    return csv


REGIME = "id,size_ratio_min,size_ratio_max,density_ratio_min,density_ratio_max,observed,precision,note"


def test_every_shipped_table_is_valid_and_sourced():
    for path in sorted((ROOT / "data").glob("*.csv")):
        t = load_table(path)
        assert t.source["citation"] and t.rows and all(r["precision"] for r in t.rows)


def test_a_table_with_bad_rows_reports_every_problem(tmp_path):
    csv = table(tmp_path, "regime", REGIME + ",colour",
                ["a,3,2,0.5,1,rises,qualitative,x,red", "a,2,3,0.5,oops,floats,guessed,y,blue"],
                columns=REGIME.split(","), source=False)
    with pytest.raises(TableError) as info:
        load_table(csv)
    text = "\n".join(info.value.problems)
    for words in ("source.citation: missing", "column colour: unknown", "row 2:size_ratio_min: 3 is above",
                  "row 3:id: 'a' used twice", "row 3:density_ratio_max: found 'oops'",
                  "row 3:observed: found 'floats'", "row 3:precision: found 'guessed'"):
        assert words in text, text


def test_regime_verdict_comes_from_the_model_and_flips_with_the_observation(tmp_path):
    """At r_l/r_s = 2.5, 0.8 < rho_l/rho_s < 1.2, e = 0.95 the model sinks (inside 0.64 ... 1.6)."""
    sinks = table(tmp_path, "regime", REGIME, ["w,2.5,2.5,0.8,1.2,sinks,qualitative,x"])
    assert compare(sinks, TRACER)[0]["verdict"] == "agrees"
    rises = table(tmp_path, "regime", REGIME, ["w,2.5,2.5,0.8,1.2,rises,qualitative,x"])
    r = compare(rises, TRACER)[0]
    assert r["verdict"] == "disagrees" and r["predicted"] == "sinks"
    wide = table(tmp_path, "regime", REGIME, ["w,2.5,2.5,0.3,3,sinks,qualitative,x"])
    assert compare(wide, TRACER)[0]["verdict"] == "partly"


def test_threshold_verdict_and_relative_difference(tmp_path):
    header = "id,quantity,value,direction,size_ratio_min,size_ratio_max,density_ratio_min,density_ratio_max,precision,note"
    R1 = float(bnp.exact_thresholds(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5).R_rho1)
    good = table(tmp_path, "threshold", header, [f"t,density_ratio,{R1:.2f},rises-below,2.5,2.5,,,printed-value,x"])
    r = compare(good, TRACER)[0]
    assert r["verdict"] == "agrees" and r["value_predicted"] == pytest.approx(R1, rel=1e-12)
    bad = table(tmp_path, "threshold", header, ["t,density_ratio,0.90,rises-below,2.5,2.5,,,printed-value,x"])
    r = compare(bad, TRACER)[0]
    assert r["verdict"] == "disagrees" and r["rel_diff"] == pytest.approx(R1 / 0.9 - 1, rel=1e-12)
    upper = table(tmp_path, "threshold", header, ["t,density_ratio,1.6,sinks-below,2.5,2.5,,,printed-value,x"])
    assert compare(upper, TRACER)[0]["verdict"] == "agrees"


def test_rise_time_curve_features(tmp_path):
    """The peak position is found independently here, on a dense grid of the model, and written to 2 digits."""
    rho = np.geomspace(0.01, 10, 20001)
    ds = bnp.evaluate(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=4.0, density_ratio=rho)
    peak = rho[int(np.argmax(np.where(ds.regime.values > 0, ds.rise_time.values, -np.inf)))]
    header = ("id,feature,along,value,reference,size_ratio_min,size_ratio_max,density_ratio_min,density_ratio_max,"
              "precision,note")
    t = table(tmp_path, "rise_time", header, ["p,peak,density_ratio,,bed_particles,4,4,0.01,10,qualitative,x",
                                              f"q,peak,density_ratio,{peak:.2f},bed_particles,4,4,0.01,10,qualitative,x",
                                              f"r,peak,density_ratio,{5 * peak:.2f},bed_particles,4,4,0.01,10,qualitative,x",
                                              "d,decreasing,size_ratio,,bed_particles,3,5,0.5,0.5,qualitative,x"])
    rows = {r["id"]: r for r in compare(t, TRACER)}
    assert rows["p"]["verdict"] == "agrees" and "peak at" in rows["p"]["predicted"]
    step = 1000 ** (1 / 299) - 1          # compare searches 300 log-spaced density ratios over 0.01 ... 10
    assert rows["q"]["value_predicted"] == pytest.approx(peak, rel=step)
    assert rows["q"]["verdict"] == "agrees" and rows["r"]["verdict"] == "disagrees"
    assert rows["d"]["verdict"] == "agrees"


def test_temperature_features(tmp_path):
    header = "id,feature,size_ratio_min,size_ratio_max,density_ratio_min,density_ratio_max,precision,note"
    t = table(tmp_path, "temperature", header, ["a,not_equipartition,2,2,1,1,printed-value,x",
                                                "b,independent_of_e,2,2,1,1,printed-value,x"])
    rows = {r["id"]: r for r in compare(t, TRACER)}
    assert rows["a"]["verdict"] == "agrees"
    assert rows["b"]["verdict"] == "disagrees" and "changes by" in rows["b"]["predicted"]


def test_assumptions_are_never_silent_and_sweeps_say_where_a_verdict_holds(tmp_path):
    t = table(tmp_path, "regime", REGIME, ["w,2.5,2.5,1.0,1.0,sinks,qualitative,x", "n,,,1,1,sinks,qualitative,x"])
    with pytest.raises(ValueError, match="assume=.e."):
        compare(t, {"phi": [0.5], "phi_ratio": [1e-8]})
    results = compare(t, {"e": [0.9, 0.95, 1.0], "phi": [0.5], "phi_ratio": [1e-8]})
    w = [r for r in results if r["id"] == "w"]
    assert [r["verdict"] for r in w] == ["disagrees", "agrees", "agrees"]
    assert all(r["verdict"] == "not comparable" for r in results if r["id"] == "n")
    text = summary(results)
    assert "agrees for e=0.95" in text and "the source gives no size ratio" in text
    assert parse_assumptions(["e=0.9,0.95,phi=0.5"]) == {"e": [0.9, 0.95], "phi": [0.5]}
    with pytest.raises(ValueError, match="allowed e, phi"):
        parse_assumptions(["temperature=3"])


def test_bnp_compare_command(tmp_path, capsys):
    data = ROOT / "data" / "literature-thresholds.csv"
    out = tmp_path / "c.nc"
    code = main(["compare", str(data), "--assume", "e=0.95,1.0,phi=0.5,phi_ratio=1e-8", "-o", str(out),
                 "--plot", str(tmp_path / "c.png")])
    printed = capsys.readouterr().out
    assert code == 0 and "yan-1atm" in printed and "Yan" in printed
    assert xr.open_dataset(out).sizes["row"] == 2 and (tmp_path / "c.png").stat().st_size > 5000
    assert main(["compare", str(data)]) == 2
    assert "--assume e" in capsys.readouterr().err


def test_specs_workflows_and_tables_share_one_key_checker(tmp_path):
    """An unknown key of a table's sidecar is reported like one of a spec or a workflow."""
    csv = table(tmp_path, "regime", REGIME, ["w,2.5,2.5,1.0,1.0,sinks,qualitative,x"])
    meta = tmp_path / "t.toml"
    meta.write_text('colour = "red"\n' + meta.read_text())
    with pytest.raises(TableError) as info:
        load_table(csv)
    assert any(p.startswith(f"{meta}: colour: unknown key; allowed kind, title, source, columns, conditions")
               for p in info.value.problems), info.value.problems
