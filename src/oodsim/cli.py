"""The `oodsim` command line: one sub-command per module, registered in COMMANDS.

Each command module exposes ``register(subparsers)`` which adds its parser and sets
``func`` (called with the parsed namespace, returns an exit code).  A :class:`UserError`
anywhere becomes one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import UserError

# module paths (relative to oodsim) whose register() adds a sub-command; order = help order
COMMANDS = [
    "sim.command",
    "trials.command",
    "dis.command",
    "evaluate.command",
    "benchmark.command",
    "viewer.command",
    "workbench.command",
]


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line and exit code 2 (argparse's default is 2 too)."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(2, f"oodsim: error: {message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="oodsim",
        description="Autonomous naval surface agents: a CLIPS Officer of the Deck per ship, "
        "physically based ship dynamics, DIS networking and a browser view.",
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"oodsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"oodsim.{name}").register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"oodsim: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("oodsim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `oodsim why RUN | head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
