"""The ``bnp`` command line. Bad input: one line on stderr, exit status 2; a failure of bnp itself: exit 1."""

from __future__ import annotations

import argparse
import sys

from .defaults import MODEL_DEFAULTS, SHAKING_DEFAULTS, THRESHOLD_DEFAULTS, TRACER_PHI_RATIO, __version__

__all__ = ["COMMAND_FLAGS", "FLAGS", "POINT_DEFAULTS", "threading_is_main", "UsageError", "STORE_HELP", "CUBE_HELP",
           "build_parser", "flag_message", "main"]

#: library parameters -> the options that set them, where the names differ (else ``--NAME``)
FLAGS = {"variables": "--var", "path": "-o", "density_ratio, mass_ratio": "--density-ratio, --mass-ratio"}
#: per command, parameters set by another option than their own (``bnp compare`` takes them from ``--assume``)
COMMAND_FLAGS = {"compare": {**{name: f"--assume {name}" for name in ("e", "phi", "phi_ratio", "size_ratio",
                                                                    "density_ratio")}, "path": "--plot"},
                 "fit": {"path": "-o"}}
#: the point ``bnp point`` evaluates by default: Fig. 4 at rho_l = rho_s
POINT_DEFAULTS = {"e": 0.95, "phi": 0.5, "phi_ratio": TRACER_PHI_RATIO, "size_ratio": 2.5}


def threading_is_main() -> bool:
    """Whether this is the main thread (signal handlers can only be set there).

    Returns
    -------
    bool
    """
    import threading

    return threading.current_thread() is threading.main_thread()


class UsageError(Exception):
    """Bad input from the user: printed as one line, exit status 2."""


def _say(args):
    return (lambda msg: None) if getattr(args, "quiet", False) else (lambda msg: print(msg, file=sys.stderr))


def _run(args) -> int:
    from .cube.spec import load_spec
    from .cube.study import default_spec, run_study

    spec = load_spec(args.spec) if args.spec else default_spec()
    progress = False if args.quiet else None
    path = run_study(spec, store=args.store, scheduler=args.scheduler, force=args.force, progress=progress,
                     log=_say(args))
    print(path)
    return 0


def _ls(args) -> int:
    import xarray as xr

    from .cube.store import cube_files, store_dir

    files = cube_files(args.store)
    if not files:
        print(f"no cubes in {store_dir(args.store)}")
        return 0
    rows = [("name", "dimensions", "variables", "created", "hash", "file")]
    for f in files:
        try:
            with xr.open_dataset(f, engine="netcdf4") as ds:
                dims = " x ".join(f"{d}:{n}" for d, n in ds.sizes.items()) or "one point"
                names = list(ds.data_vars)
                shown = ", ".join(names) if len(names) <= 4 else f"{len(names)} ({', '.join(names[:3])}, ...)"
                rows.append((ds.attrs.get("study", "?"), dims, shown, ds.attrs.get("created", "?"),
                             ds.attrs.get("spec_hash", "?"), f.name))
        except OSError as exc:
            rows.append((f.name, "unreadable", str(exc), "", "", f.name))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    return 0


def _show(args) -> int:
    from .cube.store import open_cube, resolve

    path = resolve(args.cube, args.store)
    ds = open_cube(path)
    print(f"cube: {path}")
    print(ds)
    print("\nprovenance:")
    for key in ("study", "title", "created", "spec_hash", "spec_path", "bnp_version", "model_version", "history"):
        print(f"  {key}: {ds.attrs.get(key, '')}")
    print("  versions: " + ", ".join(f"{k[8:]} {v}" for k, v in ds.attrs.items() if k.startswith("version_")))
    print("\nspec:\n" + "\n".join("  " + line for line in ds.attrs.get("spec_text", "").splitlines()))
    return 0


def _query(args) -> int:
    from .cube.query import parse_selection, query, to_csv, to_table
    from .cube.store import open_cube

    ds = open_cube(args.cube, args.store)
    subset, notes = query(ds, parse_selection(args.sel), args.var, args.method)
    for note in notes:
        print(f"bnp query: {note}", file=sys.stderr)
    if args.format == "netcdf":
        if not args.output:
            raise UsageError("--format netcdf needs -o FILE")
        subset.load().to_netcdf(args.output)
        print(args.output)
        return 0
    text = to_table(subset.load(), more="--format csv -o FILE writes them all") if args.format == "table" \
        else to_csv(subset.load())
    if args.output:
        with open(args.output, "w", encoding="utf-8") as fh:
            fh.write(text if text.endswith("\n") else text + "\n")
        print(args.output)
    else:
        print(text)
    return 0


def _point(args) -> int:
    from .model import evaluate
    from .variables import VARIABLES

    kwargs = {k: getattr(args, k) for k in ("e", "phi", "phi_ratio", "size_ratio", "dimension", "temperature",
                                             "drag_prefactor", "Gamma", "amplitude_ratio", "bed_height")}
    neither = args.mass_ratio is None and args.density_ratio is None
    kwargs["density_ratio"] = 1.0 if neither else args.density_ratio      # evaluate refuses both
    kwargs["mass_ratio"] = args.mass_ratio
    ds = evaluate(**kwargs)
    print("parameters: " + ", ".join(f"{k}={v}" for k, v in kwargs.items() if v is not None))
    for name, (units, long_name) in VARIABLES.items():
        print(f"  {name:<14} {float(ds[name]):>+18.10g}  {units:<16} {long_name}")
    return 0


def _thresholds(args) -> int:
    from .analysis.thresholds import thresholds, thresholds_path, write_thresholds
    from .cube.query import to_table
    from .cube.store import open_cube, resolve

    path = resolve(args.cube, args.store)
    ds = thresholds(open_cube(path), along=args.along, var=args.var, level=args.level)
    out = write_thresholds(ds, args.output or thresholds_path(path, args.along, args.var, args.level))
    if not args.quiet:
        named = [v for v in ("R_rho1", "R_rho2") if v in ds]
        shown = ds[named + ["n_crossings"]] if named else ds[["threshold", "direction", "n_crossings"]]
        if shown.n_crossings.size <= 200:
            print(to_table(shown.load()))
        else:
            print(f"{shown.n_crossings.size} lines; see the file")
    print(out)
    return 0


def _workflow(args) -> int:
    from .workflow import run_workflow

    outputs = run_workflow(args.workflow, store=args.store, out=args.out, scheduler=args.scheduler,
                           coarsen_factor=args.coarsen, log=_say(args))
    last = list(outputs.values())[-1]
    print(next((p for p in last if p.endswith(".html")), last[0]))
    return 0


def _plot(args) -> int:
    from . import plots
    from .cube.query import parse_selection
    from .cube.store import open_cube

    ds = open_cube(args.cube, args.store)
    obj = plots.lines(ds, args.x, args.y, by=args.by, sel=parse_selection(args.sel), title=args.title or "")
    print(plots.save(obj, args.output))
    return 0


def _check_suffix(option, path, allowed, table=None):
    """Refuse an output path before anything is computed: another suffix, a folder, the table itself."""
    from pathlib import Path

    if not path:
        return
    if not str(path).endswith(allowed):
        raise UsageError(f"{option} {path}: allowed {' or '.join('FILE' + a for a in allowed)}")
    if Path(path).is_dir():
        raise UsageError(f"{option} {path}: a folder; allowed a file name")
    if table is not None:
        csv = Path(table).with_suffix(".csv").resolve()
        if Path(path).resolve() in (csv, csv.with_suffix(".toml")):
            raise UsageError(f"{option} {path}: that is the table itself; allowed another file")


def _compare(args) -> int:
    from .analysis import compare as cmp
    from .analysis.observations import load_table

    _check_suffix("-o", args.output, (".csv", ".nc"), args.table)
    _check_suffix("--plot", args.plot, (".png", ".html"), args.table)
    table = load_table(args.table)
    print(f"{table.title}\n{table.source.get('citation', '')}\n")
    if table.kind == "measurement":
        return _compare_measurements(args, table)
    if args.cube:
        raise UsageError("--cube: only a measurement table (kind = \"measurement\") is compared with a cube")
    assume = cmp.parse_assumptions(args.assume)
    results = cmp.compare(table, assume)
    print(cmp.summary(results))
    if args.output:
        print(cmp.write(results, args.output))
    if args.plot:
        from .plots import observations_on_thresholds

        print(observations_on_thresholds(table, assume, args.plot))
    return 0


def _compare_measurements(args, table) -> int:
    from .analysis import measurements as ms
    from .analysis.compare import parse_assumptions

    assume = parse_assumptions(args.assume, ms.INPUTS)
    cube = None
    if args.cube:
        from .cube.store import open_cube

        try:
            cube = open_cube(args.cube, args.store)
        except FileNotFoundError:
            raise
        except OSError as exc:
            raise UsageError(f"--cube {args.cube}: not a netCDF cube ({exc.strerror or exc})") from None
    result = ms.compare_measurements(table, assume, cube)
    print(ms.comparison_text(result))
    if args.output:
        print(ms.write_comparison(result, args.output))
    if args.plot:
        from .plots import comparison_figure

        print(comparison_figure(result, args.plot))
    return 0


def _fit(args) -> int:
    from .analysis import fit as ft
    from .analysis import measurements as ms
    from .analysis.compare import parse_assumptions

    _check_suffix("-o", args.output, (".json", ".nc"), args.table)
    _check_suffix("--plot", args.plot, (".png", ".html"), args.table)
    free = ft.parse_free(args.free)
    table = ms.load_measurements(args.table)
    assume = parse_assumptions(args.assume, ms.INPUTS)
    result = ft.fit(table, free, assume, starts=args.starts, seed=args.seed)
    print(f"{table.title}\n{table.source.get('citation', '')}\n")
    print(ft.fit_text(result))
    if args.output:
        print(ft.write_fit(result, args.output))
    if args.plot:
        from .plots import fit_figure

        print(fit_figure(result, args.plot))
    return 0


def _data(args) -> int:
    from .analysis import measurements as ms
    from .analysis.observations import load_table

    if args.action == "new":
        if args.kind != ms.MEASUREMENT:
            raise UsageError(f"--kind {args.kind}: templates exist for measurement tables only; the shipped "
                             f"data/literature-*.toml show the other kinds")
        for path in ms.template(args.name, args.dir):
            print(path)
        return 0
    table = load_table(args.table)
    if table.kind == ms.MEASUREMENT:
        measured = ", ".join(f"{s.name} ({len(s.rows)})" for s in table.series)
        print(f"{table.path}: OK, {table.n} rows; measured: {measured}")
        needed = ms.needed_inputs(table)
        if needed:
            print(f"  not given by the table (assume or fit them): {', '.join(needed)}")
    else:
        print(f"{table.path}: OK, {len(table.rows)} rows of kind {table.kind}")
    return 0


DESCRIPTION = ("bnp: Brazil-nut segregation from the kinetic theory of Alam, Trujillo & Herrmann (2006). Bad input: "
               "one line per problem on stderr, exit status 2; a failure of bnp itself: exit status 1.")
STORE_HELP = "store folder (default: $BNP_STORE, else ./store)"
CUBE_HELP = "a cube file, or a study name in the store"


def _add_point(sub):
    p = sub.add_parser("point", help="every model variable at one parameter point (default: Fig. 4, rho_l=rho_s)")
    for name, value in POINT_DEFAULTS.items():
        p.add_argument(f"--{name.replace('_', '-')}", dest=name, type=float, default=value)
    p.add_argument("--density-ratio", dest="density_ratio", type=float, default=None)
    p.add_argument("--mass-ratio", dest="mass_ratio", type=float, default=None)
    p.add_argument("--dimension", type=int, default=MODEL_DEFAULTS["dimension"])
    p.add_argument("--temperature", default=MODEL_DEFAULTS["temperature"])
    p.add_argument("--drag-prefactor", dest="drag_prefactor", type=float, default=MODEL_DEFAULTS["drag_prefactor"])
    for name in ("Gamma", "amplitude_ratio", "bed_height"):
        p.add_argument(f"--{name.replace('_', '-')}", dest=name, type=float, default=SHAKING_DEFAULTS[name])
    p.set_defaults(func=_point)


def _add_run(sub):
    p = sub.add_parser("run", help="compute a study spec into a cube (no SPEC: the embedded default study)")
    p.add_argument("spec", nargs="?", help="a study spec (TOML); default: the embedded reverse-buoyancy study")
    p.add_argument("--store", help=STORE_HELP)
    p.add_argument("--scheduler", help="a dask.distributed scheduler address, tcp://HOST:PORT (default: local threads)")
    p.add_argument("--force", action="store_true", help="recompute even if the cube exists")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no messages; only the cube path")
    p.set_defaults(func=_run)


def _add_store_commands(sub):
    p = sub.add_parser("ls", help="the cubes in the store")
    p.add_argument("--store", help=STORE_HELP)
    p.set_defaults(func=_ls)

    p = sub.add_parser("show", help="a cube's structure and provenance")
    p.add_argument("cube", help=CUBE_HELP)
    p.add_argument("--store", help=STORE_HELP)
    p.set_defaults(func=_show)

    p = sub.add_parser("query", help="slice a saved cube")
    p.add_argument("cube", help=CUBE_HELP)
    p.add_argument("--sel", action="append", default=[], metavar="NAME=VALUE", help="select (repeatable)")
    p.add_argument("--var", nargs="+", metavar="VAR", help="variables to keep (default: all)")
    p.add_argument("--method", default="nearest", choices=["nearest", "interp"])
    p.add_argument("--format", default="table", choices=["table", "csv", "netcdf"])
    p.add_argument("-o", "--output", metavar="OUT", help="write to OUT instead of standard output")
    p.add_argument("--store", help=STORE_HELP)
    p.set_defaults(func=_query)


def _add_thresholds(sub):
    p = sub.add_parser("thresholds", help="where the intruder switches between rising and sinking, from a cube")
    p.add_argument("cube", help=CUBE_HELP)
    p.add_argument("--along", default=THRESHOLD_DEFAULTS["along"],
                   help=f"the axis to search along (default: {THRESHOLD_DEFAULTS['along']})")
    p.add_argument("--var", default=THRESHOLD_DEFAULTS["var"],
                   help=f"the variable whose crossings to find (default: {THRESHOLD_DEFAULTS['var']})")
    p.add_argument("--level", type=float, default=THRESHOLD_DEFAULTS["level"],
                   help=f"the crossing level (default {THRESHOLD_DEFAULTS['level']:g}; e.g. T_ratio at 1)")
    p.add_argument("-o", "--output", metavar="OUT", help="netCDF file to write (default: beside the cube)")
    p.add_argument("--quiet", action="store_true", help="print only the output path")
    p.add_argument("--store", help=STORE_HELP)
    p.set_defaults(func=_thresholds)


def _add_workflow(sub):
    p = sub.add_parser("workflow", help="multi-step pipelines (workflows/*.toml)")
    wsub = p.add_subparsers(dest="action", required=True)
    w = wsub.add_parser("run", help="run a workflow; unchanged steps are not redone")
    w.add_argument("workflow", help="a workflow file, e.g. workflows/reproduce-paper.toml")
    w.add_argument("--store", help=STORE_HELP)
    w.add_argument("--out", help="output folder for figures and report (default: ./out/WORKFLOW-NAME)")
    w.add_argument("--scheduler", help="a dask.distributed scheduler address for the run steps")
    w.add_argument("--coarsen", type=int, default=1, metavar="N",
                   help="reduce every range axis to about 1/N of its points (quick runs)")
    w.add_argument("--quiet", action="store_true", help="no messages; only the report path")
    w.set_defaults(func=_workflow)


def _add_compare(sub):
    p = sub.add_parser("compare", help="a data table (data/*.csv) against the model")
    p.add_argument("table", help="a CSV table with its sidecar TOML, e.g. data/literature-regimes.csv")
    p.add_argument("--assume", action="append", default=[], metavar="NAME=V[,V...][,NAME=V...]",
                   help="values of inputs the table does not give (e, phi, phi_ratio, ...; for an observation "
                        "table a list is swept, a measurement table takes one value each)")
    p.add_argument("--cube", help="measurement tables: take the predictions from this cube (a file or a study "
                                  "name; linear interpolation, no extrapolation) instead of the model")
    p.add_argument("--store", help=STORE_HELP)
    p.add_argument("-o", "--output", help="write the comparison to OUT.csv or OUT.nc")
    p.add_argument("--plot", help="FILE.png or FILE.html: measurement tables a parity plot (and the data over the "
                                  "model curve), observation tables the observations on the thresholds")
    p.set_defaults(func=_compare)


def _add_fit(sub):
    p = sub.add_parser("fit", help="fit free model inputs to a measurement table (least squares, profile CIs)")
    p.add_argument("table", help="a measurement table (kind = \"measurement\")")
    p.add_argument("--free", action="append", default=[], metavar="NAME=LO:HI", required=True,
                   help="a free parameter and its bounds (repeatable), e.g. e=0.5:1")
    p.add_argument("--assume", action="append", default=[], metavar="NAME=V[,NAME=V...]",
                   help="values of the other inputs the table does not give")
    p.add_argument("-o", "--output", help="write the fit to FIT.json or FIT.nc")
    p.add_argument("--plot", help="draw the profiles and the data over the best fit: FILE.png or FILE.html")
    p.add_argument("--starts", type=int, default=4, help="local fits from the best points of a Sobol sample "
                                                         "(default 4)")
    p.add_argument("--seed", type=int, default=0, help="the Sobol sample's seed (default 0)")
    p.set_defaults(func=_fit)


def _add_data(sub):
    p = sub.add_parser("data", help="data tables: write a template, check a table")
    dsub = p.add_subparsers(dest="action", required=True)
    d = dsub.add_parser("new", help="write the skeleton of a table, every field explained in comments")
    d.add_argument("name", help="the table's name: DIR/NAME.csv and DIR/NAME.toml")
    d.add_argument("--kind", default="measurement", help="measurement (the only kind with a template)")
    d.add_argument("--dir", default="data", help="the folder (default: data)")
    d.set_defaults(func=_data)
    d = dsub.add_parser("check", help="validate a table, every problem at once, without computing anything")
    d.add_argument("table", help="a CSV table with its sidecar TOML")
    d.set_defaults(func=_data)


def _add_plot(sub):
    p = sub.add_parser("plot", help="plot variables of a saved cube against an axis")
    p.add_argument("cube", help=CUBE_HELP)
    p.add_argument("--x", required=True, help="the axis (or derived ratio) on the horizontal axis")
    p.add_argument("--y", required=True, nargs="+", help="variables to plot")
    p.add_argument("--by", help="one curve per value of this axis")
    p.add_argument("--sel", action="append", default=[], metavar="NAME=VALUE",
                   help="fix the other axes (nearest grid value; repeatable)")
    p.add_argument("--title", help="figure title")
    p.add_argument("-o", "--output", required=True, help="FILE.png (static) or FILE.html (interactive, offline)")
    p.add_argument("--store", help=STORE_HELP)
    p.set_defaults(func=_plot)


def build_parser() -> argparse.ArgumentParser:
    """The ``bnp`` command's argument parser.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(prog="bnp", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"bnp {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_point, _add_run, _add_store_commands, _add_thresholds, _add_workflow, _add_compare, _add_fit,
                _add_data, _add_plot):
        add(sub)
    return parser


def flag_message(exc, command: str = "") -> str:
    """An error of the library in the command line's words.

    Parameters
    ----------
    exc : Exception
        A ``ValueError``; a :class:`bnp.validation.ParameterError` names its parameter by the option that set it.
    command : str, optional
        The subcommand, for parameters that it sets through another option (:data:`COMMAND_FLAGS`).

    Returns
    -------
    str
    """
    from .validation import ParameterError

    if isinstance(exc, ParameterError):
        flag = COMMAND_FLAGS.get(command, {}).get(exc.parameter) or FLAGS.get(exc.parameter) or \
            f"--{exc.parameter.replace('_', '-')}"
        return exc.for_flag(flag)
    return str(exc)


def _terminate(signum, frame):
    raise KeyboardInterrupt  # so that a write in progress removes its temporary file


def main(argv=None) -> int:
    """Run the ``bnp`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 for bad input (one line per problem on stderr), 1 for a failure of bnp itself,
        130 when interrupted.
    """
    import os
    import signal

    from .cube.spec import SpecError  # (TableError and WorkflowError are SpecErrors: one line per problem)

    parser = build_parser()
    args = parser.parse_args(argv)
    if threading_is_main():
        signal.signal(signal.SIGTERM, _terminate)
    try:
        return args.func(args)
    except SpecError as exc:  # specs and workflows: every problem on its own line
        if args.debug:
            raise
        for problem in exc.problems:
            print(f"bnp {args.command}: {problem}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        if args.debug:
            raise
        what = f"{exc.filename}: {exc.strerror}" if exc.filename else (exc.args[0] if exc.args else exc)
        print(f"bnp {args.command}: {what}", file=sys.stderr)
        return 2
    except (ValueError, UsageError) as exc:
        if args.debug:
            raise
        print(f"bnp {args.command}: {flag_message(exc, args.command)}", file=sys.stderr)
        return 2
    except BrokenPipeError:                         # the reader of standard output went away (| head)
        sys.stdout = open(os.devnull, "w")
        return 141
    except KeyboardInterrupt as exc:
        detail = f": {exc.args[0]}" if exc.args else ""
        print(f"bnp {args.command}: interrupted{detail}", file=sys.stderr)
        return 130
    except Exception as exc:  # a failure of bnp itself
        if args.debug:
            raise
        print(f"bnp {args.command}: internal error: {type(exc).__name__}: {exc} (rerun with --debug)",
              file=sys.stderr)
        return 1
