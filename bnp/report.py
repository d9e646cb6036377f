"""The claims report of a workflow: Markdown and HTML, built from computed values only."""

from __future__ import annotations

import html
from pathlib import Path

from .defaults import __version__
from .provenance import now_utc

__all__ = ["claims_markdown", "fits_markdown", "write_report", "to_html"]


def _fmt(v, unit=""):
    if v is None:
        return "—"
    return f"{v:.4g}" + (f" {unit}" if unit else "")


def claims_markdown(rows) -> str:
    """The claims as a Markdown table, followed by a paragraph on each claim that does not reproduce.

    Parameters
    ----------
    rows : list of dict
        From :func:`bnp.analysis.claims.evaluate_claims`.

    Returns
    -------
    str
    """
    agree = sum(r["verdict"] == "agrees" for r in rows)
    broken = sum(r["verdict"] == "could not be computed" for r in rows)
    lines = [f"{agree} of {len(rows)} claims agree with what the equations give"
             + (f" ({broken} could not be computed: see below)." if broken else "."), "",
             "| section | claim | printed | computed | relative difference | verdict |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        computed = _fmt(r["computed"], r["unit"]) if r["printed"] is not None else r["detail"]
        rel = "—" if r["rel_diff"] is None else f"{r['rel_diff']:+.2%}"
        verdict = {"agrees": "agrees", "does not agree": "**does not agree**"}.get(r["verdict"], r["verdict"])
        lines.append(f"| {r['section']} | {r['claim']} | {r['printed'] or 'qualitative'} | {computed} | {rel} | "
                     f"{verdict} |")
    lines += ["", "## Claims that do not reproduce", ""]
    failed = [r for r in rows if r["verdict"] in ("does not agree", "could not be computed")]
    if not failed:
        lines.append("None.")
    for r in failed:
        if r["verdict"] == "could not be computed":
            lines += [f"**{r['section']}: {r['claim']}.** It could not be computed: {r['detail']}. The workflow's "
                      f"step holds another product than the claim reads (look at the step's options).", ""]
            continue
        what = (f"The equations give {_fmt(r['computed'], r['unit'])} ({r['detail']}), where the paper prints "
                f"{r['printed']} ({r['rel_diff']:+.1%})." if r["printed"] is not None else
                f"The check does not hold: {r['detail']}.")
        reason = r["explanation"] or ("No explanation is recorded for this claim: the disagreement is new to this "
                                      "run (look at the inputs and at docs/theory.md).")
        lines += [f"**{r['section']}: {r['claim']}.** {what} Likeliest reason: {reason}", ""]
    return "\n".join(lines)


def fits_markdown(fits, rel=str) -> list[str]:
    """The "Fits" section: per fit, each parameter with its intervals, the goodness of fit, the figure.

    Parameters
    ----------
    fits : list of dict
        ``id``, ``data``, ``parameters`` (as in FIT.json), ``chi2``, ``dof``, ``text`` and ``figure`` of each fit.
    rel : callable, optional
        Path -> the link written (relative to the report).

    Returns
    -------
    list of str
        Markdown lines.
    """
    from .analysis.fit import interval_text

    if not fits:
        return []
    parts = ["## Fits", "",
             "Free inputs fitted to measurement tables by weighted least squares (multistart); intervals by profile "
             "likelihood (Delta chi2 = 1 and 3.84), standard errors from the Jacobian. An interval end that is a "
             "bound is not constrained on that side.", ""]
    for f in fits:
        parts += [f"### {f['id']}: {f['data']}", "",
                  "| parameter | best | stderr | 68 % interval | 95 % interval | constrained |", "|---|---|---|---|---|---|"]
        for name, p in f["parameters"].items():
            se = "inf" if p["stderr"] is None else f"{p['stderr']:.3g}"
            constrained = "yes" if p["constrained"] else ", ".join(
                w for w, ok in (("not below", p["constrained_below"]), ("not above", p["constrained_above"]))
                if not ok)
            best = f"{p['value']:.6g}" if p["constrained_below"] or p["constrained_above"] else "not constrained"
            parts.append(f"| {name} | {best} | {se} | "
                         f"{interval_text(p, 'ci68')} | {interval_text(p, 'ci95')} | {constrained} |")
        per = f"{f['chi2'] / f['dof']:.4g}" if f["dof"] > 0 else "undefined"
        parts += ["", f"chi2 = {f['chi2']:.6g}, dof = {f['dof']}, chi2/dof = {per}.", ""]
        if f.get("figure"):
            parts += [f"![{f['id']}]({rel(f['figure'])})", ""]
        parts += ["```", f["text"].strip(), "```", ""]
    return parts


def write_report(outputs, *, title, source, claims, figures=(), comparisons=(), fits=(), cubes=(), factor=1):
    """Write the claims report as Markdown and HTML.

    Parameters
    ----------
    outputs : tuple of path-like
        ``(report.md, report.html)``.
    title : str
        The report's title.
    source : str or path-like
        The workflow file it was made from.
    claims : list of dict
        Rows of :func:`bnp.analysis.claims.evaluate_claims`.
    figures : list of dict, optional
        ``title``, ``caption``, ``id`` and ``files`` (a PNG and an HTML file) of each figure.
    comparisons : list of dict, optional
        ``id``, ``data`` (the table), ``assumed`` (text) and ``summary`` (text) of each comparison.
    fits : list of dict, optional
        Each fit step's product (:func:`fits_markdown`).
    cubes : list of dict, optional
        ``id``, ``study``, ``hash`` and ``file`` of each cube.
    factor : int, optional
        The ``--coarsen`` factor of a reduced run (said at the top).

    Returns
    -------
    list of dict
        ``claims``.
    """
    md_path, html_path = (Path(p) for p in outputs)
    rel = lambda p: Path(p).relative_to(md_path.parent).as_posix()
    parts = [f"# {title}", "",
             f"Written by bnp {__version__} on {now_utc()} from `{source}`. Every computed value below comes from "
             f"the cubes and thresholds of this run; verdicts compare it with the printed value at the printed "
             f"precision (a number agrees when it rounds to the printed digits).", ""]
    if factor > 1:
        parts += [f"**Reduced run** (`--coarsen {factor}`): range axes have about 1/{factor} of their points. "
                  f"Thresholds are refined with the model and do not depend on the grid; grid-read features "
                  f"(peak positions) are coarser.", ""]
    if claims:
        parts += ["## Claims of the text", "", claims_markdown(claims), ""]
    if figures:
        parts += ["## Figures", ""]
    for f in figures:
        png = next(p for p in f["files"] if str(p).endswith(".png"))
        htm = next(p for p in f["files"] if str(p).endswith(".html"))
        parts += [f"### {f['title']}", ""]
        if f.get("caption"):
            parts += [f["caption"], ""]
        parts += [f"![{f['id']}]({rel(png)})", "", f"[interactive version]({rel(htm)})", ""]
    if comparisons:
        parts += ["## Comparison with experiments", "",
                  "Each observation against the model at the same conditions; e, phi and phi_ratio are assumed "
                  "(lists are swept) as the step says; rows whose source gives no size or density are not "
                  "comparable unless one is assumed.", ""]
        for c in comparisons:
            parts += [f"### {c['id']}: {c['data']} (assumed: {c['assumed']})", "", "```", c["summary"].strip(),
                      "```", ""]
    parts += fits_markdown(fits, rel)
    parts += ["## Cubes", "", "| step | study | spec hash | file |", "|---|---|---|---|"]
    for c in cubes:
        parts.append(f"| {c['id']} | {c['study']} | {c['hash']} | `{c['file']}` |")
    md = "\n".join(parts) + "\n"
    md_path.parent.mkdir(parents=True, exist_ok=True)
    md_path.write_text(md, encoding="utf-8")
    html_path.write_text(to_html(md, title), encoding="utf-8")
    return claims


def to_html(md: str, title: str) -> str:
    """A standalone HTML page of a Markdown text.

    Parameters
    ----------
    md : str
        Markdown (with tables).
    title : str
        The page's title.

    Returns
    -------
    str
    """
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
