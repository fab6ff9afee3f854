"""Entry point of the ``cablesag`` command."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from cablesag import __version__

# Each name is a module ``cablesag.cli.<name>`` exposing ``register(subparsers)``; the parser it
# adds sets ``func`` (args -> exit code) as its default.
COMMANDS = ("robots", "show", "ik", "fk", "calibrate", "workspace", "reproduce", "cache")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cablesag",
        description=(
            "Static analysis of large cable-driven parallel robots with heavy, elastic cables: "
            "cable models, inverse kinematics, forward statics, wrench-feasible workspace and "
            "the studies of Nguyen et al. (IROS 2013)."
        ),
        epilog="Run 'cablesag COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"cablesag {__version__}")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"cablesag.cli.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    args.argv = argv  # the command line, for the manifests of the output folders
    try:
        return int(args.func(args))
    except ValueError as exc:
        # Bad input: the message names the argument, the value and what is allowed.
        _say(f"error: {exc}", exc)
        return 2
    except KeyboardInterrupt as exc:
        _say("interrupted", exc)
        return 130
    except (OSError, ImportError) as exc:
        # The machine, not the input: a full disk, a lost cluster, a missing optional extra.
        _say(f"error: {exc}", exc)
        return 1


def _say(text: str, exc: BaseException) -> None:
    """One line on standard error, with the notes the exception gathered (the output folder
    left incomplete)."""
    parts = [text, *getattr(exc, "__notes__", ())]
    print("cablesag: " + "; ".join(" ".join(p.split()) for p in parts), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
