"""The paper workflow end to end on reduced grids, its caching, its claims table and its validation; bnp plot."""

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

import bnp

from bnp.analysis.claims import PAPER, evaluate_claims
from bnp.analysis.tools import printed_precision as precision
from bnp.cli import main
from bnp.workflow import Runner, WorkflowError, load_workflow, run_workflow

ROOT = Path(__file__).resolve().parents[2]
PAPER_WORKFLOW = ROOT / "workflows" / "reproduce-paper.toml"


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """The whole reproduce-paper workflow with every range axis reduced eightfold."""
    base = tmp_path_factory.mktemp("paper")
    runner = Runner(load_workflow(PAPER_WORKFLOW), store=base / "store", out=base / "out", coarsen_factor=8,
                    log=lambda m: None)
    outputs = runner.run()
    return runner, outputs, base


def test_every_figure_and_the_report_are_written(paper_run):
    runner, outputs, base = paper_run
    figures = [s.id for s in runner.wf.steps if s.kind == "figure"]
    assert len(figures) == 9
    for sid in figures:
        for path in outputs[sid]:
            p = Path(path)
            assert p.exists() and p.stat().st_size > 5000, path
            if p.suffix == ".html":
                text = p.read_text()
                assert "<html" in text.lower() and "cdn.bokeh.org" not in text   # inline resources: offline
    report = (base / "out" / "report.md").read_text()
    assert "| section | claim | printed | computed |" in report and "Reduced run" in report
    assert "## Comparison with experiments" in report and "yan-1atm" in report
    assert (base / "out" / "report.html").read_text().count("<table") == 2


def test_numeric_claims_on_reduced_grids_equal_full_precision_values(paper_run):
    """Thresholds are refined with the model, so a reduced grid gives the paper's checks the same numbers."""
    runner, _, _ = paper_run
    import bnp

    rows = {r["id"]: r for r in evaluate_claims(PAPER, runner.products)}
    exact = bnp.exact_thresholds(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5)
    assert rows["fig4-R1"]["computed"] == pytest.approx(float(exact.R_rho1), rel=1e-9)
    assert rows["fig4-R2"]["computed"] == pytest.approx(float(exact.R_rho2), rel=1e-9)
    assert rows["fig2-size"]["verdict"] == "agrees" and rows["fig7b-15"]["verdict"] == "does not agree"
    assert all(r["verdict"] != "not checked" for r in rows.values())


def test_a_changed_printed_value_changes_the_verdict(paper_run):
    """The table is computed: print 0.70 instead of 0.64 for R_rho1 and it no longer agrees; print the computed
    value for the 15 cycles and it does."""
    runner, _, _ = paper_run
    r1 = next(c for c in PAPER if c.id == "fig4-R1")
    tau = next(c for c in PAPER if c.id == "fig7b-15")
    before = {r["id"]: r["verdict"] for r in evaluate_claims([r1, tau], runner.products)}
    after = {r["id"]: r["verdict"] for r in evaluate_claims(
        [dataclasses.replace(r1, printed="0.70"), dataclasses.replace(tau, printed="71")], runner.products)}
    assert before == {"fig4-R1": "agrees", "fig7b-15": "does not agree"}
    assert after == {"fig4-R1": "does not agree", "fig7b-15": "agrees"}
    assert precision("2.6") == pytest.approx(0.05) and precision("15") == 0.5 and precision("0.284") == 0.0005


def test_unchanged_steps_are_not_redone_and_a_changed_figure_is(tmp_path):
    wf_dir = tmp_path / "workflows"
    wf_dir.mkdir()
    shutil.copytree(ROOT / "studies", tmp_path / "studies")
    text = """
name = "mini"
[[steps]]
id = "c"
kind = "run"
spec = "../studies/fig7b-rise-time.toml"
[[steps]]
id = "t"
kind = "thresholds"
cube = "c"
[[steps]]
id = "f"
kind = "figure"
style = "lines"
cube = "c"
thresholds = "t"
x = "density_ratio"
panels = [ { y = "rise_time", title = "TITLE" } ]
"""
    wf = wf_dir / "mini.toml"
    wf.write_text(text)
    logs = []
    kw = dict(store=tmp_path / "store", out=tmp_path / "out", coarsen_factor=10, log=logs.append)
    run_workflow(wf, **kw)
    assert all(" done" in m for m in logs)
    logs.clear()
    run_workflow(wf, **kw)
    assert len(logs) == 3 and all("unchanged, not redone" in m for m in logs)
    wf.write_text(text.replace("TITLE", "another title"))
    logs.clear()
    run_workflow(wf, **kw)
    assert [("not redone" in m) for m in logs] == [True, True, False]
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert set(manifest) == {"c", "t", "f"}


@pytest.mark.parametrize("body, words", [
    ('[[steps]]\nid = "a"\nkind = "bake"\n', "steps.a.kind: found 'bake'"),
    ('[[steps]]\nid = "a"\nkind = "thresholds"\ncube = "nothing"\n', "'nothing' is not an earlier step"),
    ('[[steps]]\nid = "a"\nkind = "run"\nspec = "missing.toml"\n', "does not exist"),
    ('[[steps]]\nid = "a"\nkind = "run"\n', "steps.a.spec: missing"),
    ('[[steps]]\nid = "a"\nkind = "report"\nclaims = "paper"\ncolour = 1\n', "steps.a.colour: unknown key"),
])
def test_workflow_validation(tmp_path, body, words):
    wf = tmp_path / "w.toml"
    wf.write_text('name = "w"\n' + body)
    with pytest.raises(WorkflowError) as info:
        load_workflow(wf)
    assert any(words in p for p in info.value.problems), info.value.problems


def test_bnp_plot_writes_png_and_html_and_refuses_bad_input(tmp_path, capsys):
    spec = ROOT / "studies" / "fig8-rise-time-size-ratio.toml"
    assert main(["run", str(spec), "--store", str(tmp_path), "--quiet"]) == 0
    capsys.readouterr()
    for suffix in ("png", "html"):
        out = tmp_path / f"p.{suffix}"
        assert main(["plot", "fig8-rise-time-size-ratio", "--store", str(tmp_path), "--x", "density_ratio",
                     "--y", "rise_time", "--by", "size_ratio", "-o", str(out)]) == 0
        assert out.stat().st_size > 5000
    code = main(["plot", "fig8-rise-time-size-ratio", "--store", str(tmp_path), "--x", "density_ratio",
                 "--y", "rise_time", "-o", str(tmp_path / "x.png")])
    assert code == 2 and "still varies along size_ratio" in capsys.readouterr().err
    code = main(["plot", "fig8-rise-time-size-ratio", "--store", str(tmp_path), "--x", "density_ratio",
                 "--y", "rise_time", "--by", "size_ratio", "-o", str(tmp_path / "x.pdf")])
    assert code == 2 and "allowed .png" in capsys.readouterr().err


def test_a_report_whose_claims_need_a_missing_step_does_not_load(tmp_path):
    """A missing step is a load error naming the step and the claims that need it, never "not checked"."""
    (tmp_path / "s.toml").write_text((ROOT / "studies" / "fig4-reverse-buoyancy.toml").read_text())
    wf = tmp_path / "w.toml"
    wf.write_text('name = "w"\n[[steps]]\nid = "fig4"\nkind = "run"\nspec = "s.toml"\n'
                  '[[steps]]\nid = "report"\nkind = "report"\nclaims = "paper"\n')
    with pytest.raises(WorkflowError) as info:
        load_workflow(wf)
    text = "\n".join(info.value.problems)
    assert "need a step 'fig4-thr'" in text and "fig4-R1" in text and "need a step 'fig4'" not in text
    wf.write_text(wf.read_text().replace('claims = "paper"', 'claims = "novel"'))
    with pytest.raises(WorkflowError, match="claims: found 'novel'; allowed paper"):
        load_workflow(wf)


def test_each_claim_takes_one_product_per_declared_step_and_all_compute_on_the_paper_run(paper_run):
    """A claim's compute receives only the products of its declared steps, one argument each, so it can read no
    other step; on the paper's own run every claim is computed (none "could not be computed")."""
    import inspect

    runner, _, _ = paper_run
    for claim in PAPER:
        params = list(inspect.signature(claim.compute).parameters.values())
        assert len(params) == len(claim.needs), claim.id
        assert all(p.kind == p.POSITIONAL_OR_KEYWORD for p in params), claim.id
    verdicts = {r["id"]: r["verdict"] for r in evaluate_claims(PAPER, runner.products)}
    assert set(verdicts.values()) <= {"agrees", "does not agree"}, verdicts
    with pytest.raises(ValueError, match="fig4-thr"):
        evaluate_claims([next(c for c in PAPER if c.id == "fig4-R1")], {})


def test_step_kinds_are_registered_with_their_options():
    from bnp.workflow.steps import STEPS

    assert list(STEPS) == ["run", "thresholds", "figure", "compare", "fit", "report"]
    assert STEPS["thresholds"].required == {"cube"} and "level" in STEPS["thresholds"].optional


def test_a_step_option_the_library_refuses_names_the_step(tmp_path):
    """A thresholds step along an axis the cube does not have: one line naming the file, the step and the option,
    in the API's words (no command-line flag), exit 2 from the command line."""
    (tmp_path / "s.toml").write_text((ROOT / "studies" / "fig4-reverse-buoyancy.toml").read_text())
    wf = tmp_path / "w.toml"
    wf.write_text('name = "w"\n[[steps]]\nid = "c"\nkind = "run"\nspec = "s.toml"\n'
                  '[[steps]]\nid = "t"\nkind = "thresholds"\ncube = "c"\nalong = "rho"\n')
    kw = dict(store=tmp_path / "store", out=tmp_path / "out", coarsen_factor=10, log=lambda m: None)
    with pytest.raises(WorkflowError) as info:
        run_workflow(wf, **kw)
    assert info.value.problems == [f"{wf}: steps.t: along='rho': not an axis of the cube; allowed e, density_ratio"]


@pytest.mark.parametrize("claims, words", [('["paper"]', "claims: found ['paper']; allowed paper"),
                                           (None, "steps.r.claims: missing; a report step needs it")])
def test_a_bad_claims_value_is_one_line(tmp_path, claims, words):
    wf = tmp_path / "w.toml"
    wf.write_text('name = "w"\n[[steps]]\nid = "r"\nkind = "report"\n' + (f"claims = {claims}\n" if claims else ""))
    with pytest.raises(WorkflowError) as info:
        load_workflow(wf)
    assert [p for p in info.value.problems if words in p] and len(info.value.problems) == 1, info.value.problems


def test_a_claim_whose_product_lacks_what_it_reads_is_reported_not_crashed(paper_run):
    runner, _, _ = paper_run
    r1 = next(c for c in PAPER if c.id == "fig4-R1")
    wrong = {"fig4-thr": runner.products["fig3-thr-T"]}          # crossings of T_ratio: no R_rho1
    row = evaluate_claims([r1], wrong)[0]
    assert row["verdict"] == "could not be computed" and "fig4-thr" in row["detail"]


def test_step_keys_cover_the_code_the_step_runs_even_in_other_modules():
    """The figure's selection lives in bnp.cube.query and the verdicts' precision in bnp.analysis.tools: a change
    there must change the figure's and the report's keys."""
    from bnp.workflow.keys import code_closure

    assert "bnp.cube.query" in code_closure("bnp.plots")
    assert "bnp.analysis.tools" in code_closure("bnp.analysis.claims", "bnp.report")
    assert "bnp.physics.temperature" in code_closure("bnp.analysis.thresholds")


def test_a_fit_step_and_a_measurement_comparison_reach_the_report_and_are_cached(tmp_path):
    """A SYNTHETIC measurement table (tests/analysis/synthetic.py), fitted and compared in a workflow."""
    import sys

    import numpy as np

    sys.path.insert(0, str(ROOT / "tests" / "analysis"))
    from synthetic import noisy, write_table

    m = np.geomspace(0.5, 50, 12)
    T = bnp.evaluate(e=0.93, phi=0.5, phi_ratio=1e-8, size_ratio=2.0, mass_ratio=m).T_ratio.values
    obs, sig = noisy(T, 0.02, np.random.default_rng(4))
    write_table(tmp_path / "data", "tr", {"mass_ratio": m}, {"T_ratio": obs}, errors={"T_ratio": sig},
                conditions={"phi": 0.5, "phi_ratio": 1e-8, "size_ratio": 2.0})
    wf = tmp_path / "fit.toml"
    wf.write_text("""
name = "fit"
[[steps]]
id = "cmp"
kind = "compare"
data = "data/tr.csv"
assume = { e = 0.93 }
[[steps]]
id = "e-fit"
kind = "fit"
data = "data/tr.csv"
free = { e = [0.5, 1.0], drag_prefactor = [0.1, 1.0] }
[[steps]]
id = "report"
kind = "report"
claims = "none"
""")
    logs = []
    kw = dict(store=tmp_path / "store", out=tmp_path / "out", log=logs.append)
    outputs = run_workflow(wf, **kw)
    fit_json = json.loads(Path(next(p for p in outputs["e-fit"] if str(p).endswith(".json"))).read_text())
    assert fit_json["parameters"]["e"]["constrained"] and not fit_json["parameters"]["drag_prefactor"]["constrained"]
    report = (tmp_path / "out" / "report.md").read_text()
    assert "## Fits" in report and "| e | 0.9" in report and "| drag_prefactor | not constrained |" in report
    assert "not below, not above" in report and "![e-fit](fit/e-fit.png)" in report
    assert "## Comparison with experiments" in report and "chi2/N" in report and "## Claims" not in report
    logs.clear()
    run_workflow(wf, **kw)
    assert len(logs) == 3 and all("unchanged, not redone" in m for m in logs)


@pytest.mark.parametrize("free, words", [
    ('{ rho = [0, 1] }', "steps.f.free: free='rho': not a model input"),
    ('{ e = [1, 0.5] }', "allowed LO < HI"),
    ('{ phi = [0.1, 0.6] }', "both free and fixed by the table"),
])
def test_a_bad_fit_step_is_refused_when_the_workflow_loads(tmp_path, free, words):
    import sys

    sys.path.insert(0, str(ROOT / "tests" / "analysis"))
    from synthetic import write_table

    write_table(tmp_path, "tr", {"mass_ratio": [1.0, 2.0]}, {"T_ratio": [1.0, 1.1]}, errors={"T_ratio": [0.1, 0.1]},
                conditions={"phi": 0.5, "phi_ratio": 1e-8, "size_ratio": 2.0})
    wf = tmp_path / "w.toml"
    wf.write_text(f'name = "w"\n[[steps]]\nid = "f"\nkind = "fit"\ndata = "tr.csv"\nfree = {free}\n')
    with pytest.raises(WorkflowError) as info:
        load_workflow(wf)
    assert any(words in p for p in info.value.problems), info.value.problems
