"""Arguments, output and console shared by the ``cablesag`` sub-commands.

Each ``add_*`` function adds a group of options to a sub-command's parser; the matching
``*_from_args`` function turns the parsed values into what the library takes. Heavy imports
(rich, the robot loader) happen inside the functions, so that ``cablesag --help`` stays fast.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import textwrap
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterable
    from pathlib import Path

    from rich.console import Console
    from rich.table import Table

    from cablesag.output import RunFolder
    from cablesag.robot import Robot

DEFAULT_ROBOT = "cogiro"
ROBOT_HELP = f"built-in name, our .toml file or a CASPR *_cables.xml (default: {DEFAULT_ROBOT})"
#: Width of the tables when the output is not a terminal (a pipe, a file, a test's capture).
PIPE_WIDTH = 160


# ---------------------------------------------------------------------------------------------
# Help


class HelpFormatter(argparse.HelpFormatter):
    """Wraps each paragraph of a description or epilog; keeps indented lines (examples) as typed."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        # Never split "./cablesag-workspace/" or "hefty-r2" at their hyphens.
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        blocks = []
        for block in text.strip("\n").split("\n\n"):
            if any(line.startswith("  ") for line in block.splitlines()):
                blocks.append("\n".join(indent + line for line in block.splitlines()))
            else:
                blocks.append(
                    textwrap.fill(
                        " ".join(block.split()),
                        width,
                        initial_indent=indent,
                        subsequent_indent=indent,
                        break_on_hyphens=False,
                    )
                )
        return "\n\n".join(blocks)


def epilog(*paragraphs: str, examples: tuple[str, ...] = ()) -> str:
    """Epilog text for :class:`HelpFormatter`: paragraphs, then indented example commands."""
    parts = list(paragraphs)
    if examples:
        parts.append("\n".join(["Examples:", *(f"  {line}" for line in examples)]))
    return "\n\n".join(parts)


# ---------------------------------------------------------------------------------------------
# Robot


def add_robot_arguments(parser: argparse.ArgumentParser, *, positional: bool = False) -> None:
    """Add the robot (``--robot`` or a positional ``robot``) and the ``--EA``/``--w`` options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The sub-command's parser.
    positional : bool
        Take the robot as an optional positional argument instead of ``--robot``.
    """
    if positional:
        parser.add_argument("robot", nargs="?", default=DEFAULT_ROBOT, help=ROBOT_HELP)
    else:
        parser.add_argument("--robot", default=DEFAULT_ROBOT, metavar="ROBOT", help=ROBOT_HELP)
    parser.add_argument(
        "--EA",
        type=float,
        default=None,
        metavar="N",
        help="cable axial stiffness [N] (needed for a CASPR model; replaces the file's)",
    )
    parser.add_argument(
        "--w",
        type=float,
        default=None,
        metavar="N_PER_M",
        help="cable weight per unit length [N/m] (needed for a CASPR model)",
    )


def robot_from_args(args: argparse.Namespace) -> Robot:
    """The robot named by the arguments of :func:`add_robot_arguments`."""
    from cablesag.robot import load_robot

    return load_robot(args.robot, EA=args.EA, w=args.w)


# ---------------------------------------------------------------------------------------------
# Pose and mass


def add_euler_arguments(
    parser: argparse.ArgumentParser,
    *,
    help: str = "intrinsic X-Y-Z Euler angles [rad, or deg with --degrees] (default: 0 0 0)",
) -> None:
    """Add ``--euler A B C`` (default 0 0 0) and ``--degrees``."""
    parser.add_argument(
        "--euler",
        nargs=3,
        type=float,
        metavar=("A", "B", "C"),
        default=(0.0, 0.0, 0.0),
        help=help,
    )
    parser.add_argument("--degrees", action="store_true", help="--euler is in degrees")


def add_pose_arguments(
    parser: argparse.ArgumentParser,
    *,
    required: bool = False,
    position_help: str = "platform origin in the world frame [m]",
) -> None:
    """Add ``--position`` or ``--com`` (one of them, optionally required) and the Euler angles.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The sub-command's parser.
    required : bool
        Whether one of ``--position`` and ``--com`` must be given.
    position_help : str
        Help text of ``--position``.
    """
    where = parser.add_mutually_exclusive_group(required=required)
    where.add_argument(
        "--position", nargs=3, type=float, metavar=("X", "Y", "Z"), help=position_help
    )
    where.add_argument(
        "--com",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="platform centre of mass in the world frame [m]",
    )
    add_euler_arguments(parser)


def euler_from_args(args: argparse.Namespace) -> np.ndarray:
    """The Euler angles of :func:`add_euler_arguments` [rad], shape (3,)."""
    euler = np.asarray(args.euler, dtype=np.float64)
    return np.deg2rad(euler) if args.degrees else euler


def pose_from_args(args: argparse.Namespace, robot: Robot) -> tuple[np.ndarray | None, np.ndarray]:
    """The platform origin [m] (None if neither ``--position`` nor ``--com``) and Euler [rad]."""
    from cablesag import geometry

    euler = euler_from_args(args)
    if args.position is not None:
        return np.asarray(args.position, dtype=np.float64), euler
    if args.com is not None:
        return geometry.position_from_com(robot, args.com, euler), euler
    return None, euler


def add_mass_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--mass KG`` (default: the robot's platform)."""
    parser.add_argument(
        "--mass",
        type=float,
        default=None,
        metavar="KG",
        help="total moving mass at the centre of mass [kg] (default: the robot's platform)",
    )


# ---------------------------------------------------------------------------------------------
# Output


def add_json_argument(
    parser: argparse.ArgumentParser, *, help: str = "print one JSON object instead of tables"
) -> None:
    """Add ``--json``."""
    parser.add_argument("--json", action="store_true", help=help)


def run_folder(args: argparse.Namespace, path: Path, *, may_write: Iterable[str]) -> RunFolder:
    """The output folder of a command (``cablesag.output.RunFolder``): its manifest records the
    command line and the parsed options.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (with ``argv``, the command line, set by ``cablesag.cli.main``).
    path : Path
        The folder (``--out``).
    may_write : iterable of str
        Names of the files the command can write.
    """
    import shlex

    from cablesag.output import RunFolder

    options = {k: v for k, v in vars(args).items() if k not in ("func", "argv")}
    return RunFolder(
        path,
        command=shlex.join(["cablesag", *getattr(args, "argv", [])]),
        inputs=jsonable({k: str(v) if hasattr(v, "__fspath__") else v for k, v in options.items()}),
        may_write=may_write,
    )


def jsonable(value: Any) -> Any:
    """Plain JSON values from numpy arrays and scalars, nested in dicts, lists and tuples.

    Arrays become nested lists of floats (ints and bools stay so); non-finite floats become
    None, so that the output is valid JSON.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.ndim > 0:
            return [jsonable(v) for v in value]
        value = value[()]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.str_):
        return str(value)
    return value


def floats(values: Any) -> Any:
    """An array as nested lists of floats, non-finite values as None (a float for 0-d)."""
    return jsonable(np.asarray(values, dtype=np.float64))


def dumps_json(data: Any) -> str:
    """``data`` as indented JSON text (numpy values converted by :func:`jsonable`)."""
    return json.dumps(jsonable(data), indent=2, allow_nan=False)


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON on standard output."""
    sys.stdout.write(dumps_json(data) + "\n")


def console() -> Console:
    """A rich console for the tables: the terminal's width, or wide enough when piped."""
    from rich.console import Console

    detected = Console()
    if detected.is_terminal:
        return detected
    # Not a terminal: rich would assume 80 columns and fold the tables.
    return Console(width=max(detected.width, PIPE_WIDTH))


def table(title: str | None = None, **options: Any) -> Table:
    """A rich table whose title (markup) is printed on one line when wider than the table."""
    from rich.table import Table
    from rich.text import Text

    class _Table(Table):
        # Rich folds a title to the table's width: a long title over narrow columns would
        # break into several lines, so it is left whole (and left-aligned) instead.
        def __rich_console__(self, console: Any, options: Any) -> Any:
            if isinstance(self.title, str):
                width = min(self.__rich_measure__(console, options).maximum, options.max_width)
                title = Text.from_markup(self.title, style=self.title_style or "table.title")
                if title.cell_len > width:
                    title.no_wrap, title.overflow = True, "ignore"
                    whole = copy.copy(self)
                    whole.title = title
                    return Table.__rich_console__(whole, console, options)
            return Table.__rich_console__(self, console, options)

    return _Table(title=title, **options)
