"""The ``venosus`` command line: one subcommand per part.

Each part's subcommands live in ``venosus.cli.<part>`` (a ``register(subparsers)`` function): the
command line is the top of the data flow and may use every part. This module only dispatches and turns :class:`~venosus.errors.VenosusError` into a
one-line message with the exit status of :mod:`venosus.errors`, never a traceback.
"""

from __future__ import annotations

from venosus.runtime import default_to_one_thread

default_to_one_thread()  # before numpy/scipy load (they read the thread count once)

import argparse  # noqa: E402
import importlib
import os
import sys

from venosus import __version__
from venosus.errors import VenosusError
from venosus.runtime import one_blas_thread
from venosus.io.schema import printable

#: (subcommand, module providing ``register``); a part whose module is absent is skipped.
PARTS = (
    ("oned", "venosus.cli.oned"),
    ("wall", "venosus.cli.wall"),
    ("fetal", "venosus.cli.fetal"),
    ("doppler", "venosus.cli.doppler"),
    ("dv", "venosus.cli.dv"),
    ("fsi", "venosus.cli.fsi"),
    ("demo", "venosus.cli.demo"),
)


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (the flag, the value, what was expected), exit status 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="venosus", description="venosus: biomechanics of fetal veins (Leinan 2012), one command per part")
    parser.add_argument("--version", action="version", version=f"venosus {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module in PARTS:
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name and module.startswith(exc.name):
                continue  # that part is not installed in this build
            raise
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; the exit status follows :mod:`venosus.errors` (0, 2 input, 3 computation,
    4 output, 1 internal error)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with one_blas_thread():
            return int(args.func(args) or 0)
    except VenosusError as exc:  # one line, whatever a quoted key or value holds (newlines, NUL)
        print(f"venosus {args.command}: error: {printable(str(exc))}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print(f"venosus {args.command}: interrupted; results written so far are kept", file=sys.stderr)
        return 130
    except (MemoryError, OverflowError, RecursionError) as exc:  # a size the checks did not bound
        print(f"venosus {args.command}: error: the input asks for more than this machine can compute "
              f"({type(exc).__name__}); reduce the sizes or counts given", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: one line, the traceback on request
        if os.environ.get("VENOSUS_DEBUG"):
            raise
        print(f"venosus {args.command}: internal error: {type(exc).__name__}: {exc} (a bug; "
              f"VENOSUS_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
