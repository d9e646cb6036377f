"""The claims report of a workflow: Markdown and HTML, built from computed values only."""

from __future__ import annotations

import html
from pathlib import Path

from . import __version__
from .claims import claim_set, evaluate_claims
from .store import now_utc


def _fmt(v, unit=""):
    if v is None:
        return "—"
    return f"{v:.4g}" + (f" {unit}" if unit else "")


def claims_markdown(rows) -> str:
    agree = sum(r["verdict"] == "agrees" for r in rows)
    lines = [f"{agree} of {len(rows)} claims agree with what the equations give "
             f"({sum(r['verdict'] == 'not checked' for r in rows)} not checked).", "",
             "| section | claim | printed | computed | relative difference | verdict |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        computed = _fmt(r["computed"], r["unit"]) if r["printed"] is not None else r["detail"]
        rel = "—" if r["rel_diff"] is None else f"{r['rel_diff']:+.2%}"
        verdict = {"agrees": "agrees", "does not agree": "**does not agree**"}.get(r["verdict"], r["verdict"])
        lines.append(f"| {r['section']} | {r['claim']} | {r['printed'] or 'qualitative'} | {computed} | {rel} | "
                     f"{verdict} |")
    lines += ["", "## Claims that do not reproduce", ""]
    failed = [r for r in rows if r["verdict"] == "does not agree"]
    if not failed:
        lines.append("None.")
    for r in failed:
        what = (f"The equations give {_fmt(r['computed'], r['unit'])} ({r['detail']}), where the paper prints "
                f"{r['printed']} ({r['rel_diff']:+.1%})." if r["printed"] is not None else
                f"The check does not hold: {r['detail']}.")
        reason = r["explanation"] or ("No explanation is recorded for this claim: the disagreement is new to this "
                                      "run (look at the inputs and at docs/theory.md).")
        lines += [f"**{r['section']}: {r['claim']}.** {what} Likeliest reason: {reason}", ""]
    return "\n".join(lines)


def write_report(wf, products, figures, outputs, options, factor=1):
    md_path, html_path = (Path(p) for p in outputs)
    rows = evaluate_claims(claim_set(options["claims"]), products)
    title = options.get("title", wf.title)
    parts = [f"# {title}", "",
             f"Written by bnp {__version__} on {now_utc()} from `{wf.path}`. Every computed value below comes from "
             f"the cubes and thresholds of this run; verdicts compare it with the printed value at the printed "
             f"precision (a number agrees when it rounds to the printed digits).", ""]
    if factor > 1:
        parts += [f"**Reduced run** (`--coarsen {factor}`): range axes have about 1/{factor} of their points. "
                  f"Thresholds are refined with the model and do not depend on the grid; grid-read features "
                  f"(peak positions) are coarser.", ""]
    parts += ["## Claims of the text", "", claims_markdown(rows), "", "## Figures", ""]
    for sid, outs in figures.items():
        step = wf.step(sid)
        png = next(Path(p) for p in outs if p.endswith(".png"))
        htm = next(Path(p) for p in outs if p.endswith(".html"))
        rel = lambda p: Path(p).relative_to(md_path.parent).as_posix()
        parts += [f"### {step.options.get('title', sid)}", ""]
        if step.options.get("caption"):
            parts += [step.options["caption"], ""]
        parts += [f"![{sid}]({rel(png)})", "", f"[interactive version]({rel(htm)})", ""]
    compares = [s for s in wf.steps if s.kind == "compare" and s.id in products]
    if compares:
        parts += ["## Comparison with experiments", "",
                  "Each observation against the model at the same conditions; e, phi and phi_ratio are assumed "
                  "(lists are swept) as the step says; rows whose source gives no size or density are not "
                  "comparable unless one is assumed.", ""]
        for s in compares:
            assume = ", ".join(f"{k} = {v}" for k, v in s.options.get("assume", {}).items())
            parts += [f"### {s.id}: {s.options['data']} (assumed: {assume})", "", "```", products[s.id].strip(),
                      "```", ""]
    parts += ["## Cubes", "", "| step | study | spec hash | file |", "|---|---|---|---|"]
    for s in wf.steps:
        if s.kind == "run" and s.id in products:
            c = products[s.id]
            parts.append(f"| {s.id} | {c.attrs.get('study')} | {c.attrs.get('spec_hash')} | "
                         f"`{c.encoding.get('source', '')}` |")
    md = "\n".join(parts) + "\n"
    md_path.parent.mkdir(parents=True, exist_ok=True)
    md_path.write_text(md, encoding="utf-8")
    html_path.write_text(to_html(md, title), encoding="utf-8")
    return rows


def to_html(md: str, title: str) -> str:
    import markdown

    body = markdown.markdown(md, extensions=["tables"])
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse;font-size:90%}}td,th{{border:1px solid #ccc;padding:3px 6px;vertical-align:top}}
img{{max-width:100%}}</style></head><body>
{body}
</body></html>
"""
