"""The ``valvedep`` command. Thin: it parses, calls the API, prints.

Every :class:`valvedep.ValvedepError` becomes one line on stderr and exit code 2; so does a
malformed command line. Numbers with units are accepted where a person would type them
("0.5 mm", "1.2 m/s", "120 C").
"""

from __future__ import annotations

import argparse
import sys

from .errors import InputError, ValvedepError
from .units import parse_quantity

EXIT_USER_ERROR = 2


class _Parser(argparse.ArgumentParser):
    """argparse, but a bad command line is one line on stderr and exit code 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise _UsageError(f"{self.prog}: {message} (see '{self.prog} --help')")


class _UsageError(Exception):
    pass


def _cmd_run(args) -> int:
    raise InputError("'valvedep run' (the coupled flow-particle-deposition run) is not "
                     "available yet in this version; see README 'Status'. Available now: "
                     "criterion, calibrate, verify")


def _cmd_criterion(args) -> int:
    from .particles.criterion import assess_impact, format_assessment, parse_body
    result = assess_impact(
        particle=parse_body(args.particle, role="particle"),
        target=parse_body(args.target, role="target"),
        angle_deg=parse_quantity(args.angle, "angle"),
        velocity=None if args.velocity is None else parse_quantity(args.velocity, "velocity"),
        calibration=args.calibration,
    )
    print(format_assessment(result))
    if args.json:
        from .report import Report
        print(Report("", [], [], data=result).json_line())
    return 0


def _cmd_calibrate(args) -> int:
    from .particles.calibration import write_calibration
    from .particles.calibration_fit import calibrate_from_csv
    cal = calibrate_from_csv(args.data, height_step=parse_quantity(args.step, "length"))
    write_calibration(cal, args.out)
    print(cal.summary())
    print(f"wrote {args.out}")
    return 0


def _cmd_verify(args) -> int:
    from .cases.verification import run_verification
    report = run_verification(args.name)
    print(report.text())
    if args.json:
        print(report.json_line())
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="valvedep", description=__doc__.splitlines()[0])
    from . import __version__
    parser.add_argument("--version", action="version", version=f"valvedep {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("run", help="run a valve case end to end (default: the bundled case)")
    p.add_argument("case", nargs="?", help="case file or bundled case name")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("criterion", help="adhesion criterion of one particle-target pair")
    p.add_argument("--particle", required=True, metavar="MATERIAL:DIAMETER",
                   help="e.g. colloid:1mm")
    p.add_argument("--target", required=True, metavar="MATERIAL:(plate|DIAMETER)",
                   help="e.g. iron:plate or copper:0.5mm")
    p.add_argument("--angle", default="0", metavar="DEG",
                   help="tilt of the target plate from horizontal / impact obliquity (default 0)")
    p.add_argument("--velocity", default=None, metavar="V",
                   help="impact speed to adjudicate, e.g. '0.5 m/s'")
    p.add_argument("--calibration", default="drop-tests", metavar="NAME|FILE",
                   help="adhesion-constant calibration: drop-tests (default), paper-theory, "
                        "or a file written by 'valvedep calibrate'")
    p.add_argument("--json", action="store_true", help="print a JSON object as the last line")
    p.set_defaults(func=_cmd_criterion)

    p = sub.add_parser("calibrate", help="fit per-pair adhesion constants to drop-test data")
    p.add_argument("data", help="CSV of drop tests (see README 'calibrate')")
    p.add_argument("--out", required=True, help="calibration file to write (.json)")
    p.add_argument("--step", default="1 cm",
                   help="height resolution of the trials (default 1 cm)")
    p.set_defaults(func=_cmd_calibrate)

    p = sub.add_parser("verify", help="run a named verification and print its table")
    p.add_argument("name", help="verification name (e.g. paper)")
    p.add_argument("--json", action="store_true", help="print a JSON object as the last line")
    p.set_defaults(func=_cmd_verify)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return args.func(args)
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_USER_ERROR
    except ValvedepError as exc:
        message = " ".join(str(exc).split())
        print(f"valvedep: error: {message}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("valvedep: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
