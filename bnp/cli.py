"""The ``bnp`` command line. Bad input: one line on stderr, exit status 2; a failure of bnp itself: exit 1."""

from __future__ import annotations

import argparse
import sys

from . import __version__


class UsageError(Exception):
    """Bad input from the user: printed as one line, exit status 2."""


def _point(args) -> int:
    from .model import evaluate
    from .variables import VARIABLES

    kwargs = {k: getattr(args, k) for k in ("e", "phi", "phi_ratio", "size_ratio", "dimension", "temperature",
                                             "drag_prefactor", "Gamma", "amplitude_ratio", "bed_height")}
    if args.mass_ratio is not None and args.density_ratio is not None:
        raise ValueError("--density-ratio, --mass-ratio: both given; give exactly one of them")
    if args.mass_ratio is not None:
        kwargs["mass_ratio"] = args.mass_ratio
    else:
        kwargs["density_ratio"] = 1.0 if args.density_ratio is None else args.density_ratio
    ds = evaluate(**kwargs)
    print("parameters: " + ", ".join(f"{k}={v}" for k, v in kwargs.items()))
    for name, (units, long_name) in VARIABLES.items():
        print(f"  {name:<14} {float(ds[name]):>+18.10g}  {units:<16} {long_name}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bnp", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"bnp {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("point", help="every model variable at one parameter point (default: Fig. 4, rho_l=rho_s)")
    p.add_argument("--e", type=float, default=0.95)
    p.add_argument("--phi", type=float, default=0.5)
    p.add_argument("--phi-ratio", dest="phi_ratio", type=float, default=1e-8)
    p.add_argument("--size-ratio", dest="size_ratio", type=float, default=2.5)
    p.add_argument("--density-ratio", dest="density_ratio", type=float, default=None)
    p.add_argument("--mass-ratio", dest="mass_ratio", type=float, default=None)
    p.add_argument("--dimension", type=int, default=3)
    p.add_argument("--temperature", default="barrat-trizac")
    p.add_argument("--drag-prefactor", dest="drag_prefactor", type=float, default=0.25)
    p.add_argument("--Gamma", type=float, default=5.0)
    p.add_argument("--amplitude-ratio", dest="amplitude_ratio", type=float, default=0.01)
    p.add_argument("--bed-height", dest="bed_height", type=float, default=10.0)
    p.set_defaults(func=_point)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, UsageError) as exc:
        if args.debug:
            raise
        print(f"bnp {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"bnp {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a failure of bnp itself
        if args.debug:
            raise
        print(f"bnp {args.command}: internal error: {type(exc).__name__}: {exc} (rerun with --debug)",
              file=sys.stderr)
        return 1
