"""What the subcommands share: their parser (help layout, examples, ``-q``/``-v``), the input
options (``--format``/``--axes``, ``--init``/``--config``) and the loading of the run files.

Only the standard library is imported here: every command module registers its parser at
start-up, before numpy loads (`schuler.cli.main` sets numpy's threads first).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TYPE_CHECKING, TypeAlias

from .examples import EXAMPLES

if TYPE_CHECKING:
    from .._batch import FloatArray
    from ..files.run_config import RunConfig

Subcommands: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"
"""What ``ArgumentParser.add_subparsers`` returns: each command module's ``add_parser`` takes it."""

Run: TypeAlias = Callable[[argparse.Namespace], int]
"""A command's ``run(args)``: the exit code."""

FORMATS = ["auto", "csv", "psins", "text"]
"""The IMU file formats of ``--format`` (the readers of crates/schuler-io)."""


class Formatter(argparse.HelpFormatter):
    """argparse's formatter, but keeping the line breaks of a text (so that the examples stay one
    per line, unwrapped, to copy) and wrapping each other line by itself."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        import textwrap

        return "\n".join(
            indent + line  # an example: one line, to copy and paste
            if line.startswith("  ")
            else textwrap.fill(line, width, initial_indent=indent, subsequent_indent=indent)
            for line in text.splitlines()
        )


def command(
    sub: Subcommands, name: str, run: Run, help: str, description: str
) -> argparse.ArgumentParser:
    """The parser of subcommand ``name``: its help and description, its examples (from
    [`EXAMPLES`][schuler.cli.examples.EXAMPLES]) at the end of its ``--help``, the output
    options ``-q``/``-v``, and ``run`` to call with the parsed arguments."""
    parser = sub.add_parser(
        name,
        help=help,
        description=description,
        epilog="examples:\n" + "\n".join(f"  {line}" for line in EXAMPLES[name]),
        formatter_class=Formatter,
    )
    group = parser.add_argument_group("output")
    group.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="no progress bar or summary lines; what the command exists to print (--json, a "
        "table not written to a file) still prints, errors always",
    )
    group.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="also say what is read, chosen and written, with timings (-vv: more)",
    )
    parser.set_defaults(func=run)
    return parser


def floats(count: str) -> Callable[[str], tuple[float, ...]]:
    """An argparse type: comma-separated floats, as many as ``count`` says ("3", "2,3")."""
    allowed = [int(n) for n in count.split(",")]

    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(x) for x in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"not numbers: {text!r}") from None
        if len(values) not in allowed:
            raise argparse.ArgumentTypeError(f"give {' or '.join(map(str, allowed))} numbers")
        return values

    return parse


def add_input_options(parser: argparse.ArgumentParser, default_format: str | None) -> None:
    """``--format`` and ``--axes`` of an IMU file (``default_format`` None: the run
    configuration's ``[input]``, else auto)."""
    parser.add_argument("--format", choices=FORMATS, default=default_format)
    parser.add_argument(
        "--axes", default=None, help="the file's body axes, e.g. RFU, FLU (default: the format's)"
    )


def add_run_options(parser: argparse.ArgumentParser, init_help: str) -> None:
    """``--init`` (the initial state) and ``--config`` (the run configuration), as
    [`run_files`][schuler.cli._common.run_files] reads them."""
    parser.add_argument("--init", metavar="INIT", help=init_help)
    parser.add_argument(
        "--config", metavar="CONFIG.toml", help="run configuration (see docs/navigation.md)"
    )


def run_files(args: argparse.Namespace) -> tuple[RunConfig, FloatArray | None]:
    """The run configuration (``--config``) and initial state (``--init``, else the config's);
    [`UsageError`][schuler.cli._common.UsageError] says what is wrong with them."""
    from ..files import run_config

    try:
        run = run_config.load_config(args.config) if args.config else run_config.RunConfig()
        initial = run_config.load_initial(args.init) if args.init else run.initial
    except run_config.ConfigError as error:
        raise UsageError(str(error)) from None
    return run, initial


class UsageError(Exception):
    """A request that cannot be run as given (options that do not go together, a bad run
    file): `schuler.cli.main` prints ``schuler COMMAND: MESSAGE`` on stderr and exits 2, as
    argparse does for a bad option."""
