"""The ``schuler`` command line: [`main`][schuler.cli.main] and the parser of its subcommands.

Each subcommand is a module of this package with ``add_parser(sub)`` (its arguments, through
`schuler.cli._common.command`) and ``run(args)`` (the exit code); its examples are in
`schuler.cli.examples`. The commands print; the library they call returns or logs (the
``schuler`` logger, shown on stderr with ``-v``). Each command imports the library only when it
runs, so that ``schuler --help`` and a mistyped option stay fast and numpy's threads are set
before numpy loads.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

from ._common import Formatter, UsageError

log = logging.getLogger("schuler")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``schuler`` and its subcommands (in the order of ``--help``)."""
    from . import (
        align,
        allan,
        analyze,
        attitude_errors,
        calibrate,
        crosscheck,
        demo,
        integrate,
        navigate,
        report,
        selftest,
        simulate,
        simulate_table,
    )

    parser = argparse.ArgumentParser(
        prog="schuler",
        description="schuler: strapdown inertial navigation (Rust core, Python front). "
        "`schuler COMMAND --help` describes each command, with examples; docs/ and `make docs` "
        "have the tutorials.",
        epilog="getting started:\n"
        "  schuler demo\n"
        "  schuler selftest MY_IMU.csv\n"
        "  schuler navigate MY_IMU.csv --align-first 300 --lat 34.25 --lon 108.9 --h 380 "
        "-o nav.csv\n"
        "  schuler report nav.csv -o report.html",
        formatter_class=Formatter,
    )
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in (
        demo,
        attitude_errors,
        simulate,
        allan,
        navigate,
        integrate,
        crosscheck,
        align,
        analyze,
        report,
        selftest,
        simulate_table,
        calibrate,
    ):
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``schuler`` command."""
    # The work runs in Rust threads; numpy's BLAS threads (started when numpy loads, which the
    # native module does) would only spin against them on a small machine. The CLI does no
    # linear algebra large enough to need them. Set before anything imports numpy.
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")
    from ..errors import SchulerError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    _configure_logging(args.quiet, args.verbose)
    if log.isEnabledFor(logging.DEBUG):
        log.debug("%s %s: %s", _version(), args.command, vars(args))
    start = time.perf_counter()
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # here, so that a closed pipe is caught below, not at exit
    except UsageError as error:
        print(f"schuler {args.command}: {error}", file=sys.stderr)
        return 2
    except SchulerError as error:
        print(f"schuler: error: {error}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # the reader of stdout went away (`schuler demo | head`): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the interpreter's final flush is silent
        return 141  # 128 + SIGPIPE, as a shell tool killed by it
    except OSError as error:  # a path that does not exist, a directory, no permission
        name = f" {error.filename!r}" if error.filename else ""
        print(
            f"schuler {args.command}: error: cannot use{name}: {error.strerror or error}; "
            "check the path",
            file=sys.stderr,
        )
        return 1
    except KeyboardInterrupt:
        print(f"schuler {args.command}: interrupted", file=sys.stderr)
        return 130
    log.info("%s: done in %.2f s (exit %d)", args.command, time.perf_counter() - start, code)
    return code


def _configure_logging(quiet: bool, verbose: int) -> None:
    """``-v`` prints the INFO records of the ``schuler`` logger to stderr, ``-vv`` DEBUG ones;
    ``-q`` keeps errors only."""
    level = (
        logging.ERROR if quiet else [logging.WARNING, logging.INFO, logging.DEBUG][min(verbose, 2)]
    )
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("schuler: %(message)s"))
    log.handlers[:] = [handler]
    log.setLevel(level)
    log.propagate = False


def _version() -> str:
    # importlib.metadata costs ~30 ms at start-up, so it is asked only when needed.
    from importlib import metadata

    try:
        return metadata.version("schuler")
    except metadata.PackageNotFoundError:  # running from a source tree without installing
        return "unknown"


class _VersionAction(argparse.Action):
    """``--version``: the version is looked up only when asked for."""

    def __init__(self, option_strings: list[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, help="print the version and exit")

    def __call__(self, parser: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> None:
        print(f"schuler {_version()}")
        parser.exit()


__all__ = ["build_parser", "main"]
