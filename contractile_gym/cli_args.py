"""Argument types and checks shared by the ``contractile-gym`` subcommands.

Every subcommand checks all of its arguments before it does any work (a bad ``--plot``
must not surface after minutes of episodes), and each failure names the option and the
value.  A failed check raises :class:`UsageError`; ``contractile_gym.cli.main`` turns it
into exit code 2 and one line ``contractile-gym <command>: error: ...`` on stderr.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path

PROG = "contractile-gym"


class UsageError(ValueError):
    """A bad argument or option value; the message names the option and the value."""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows ``(default: X)`` after each option's help, except where the default says
    nothing (None, a switch's False) or the help text already explains it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        help_ = action.help or ""
        # identity, not equality: a default of 0 is worth showing, a switch's False is not
        if any(action.default is d for d in (None, False, argparse.SUPPRESS)) or (
                "default" in help_):
            return help_
        return super()._get_help_string(action)


def integer(text: str) -> int:
    """argparse type: any integer (the others build on it)."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0 (seeds)."""
    value = integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def path_arg(text: str) -> str:
    """argparse type: a file or folder name (an empty one would mean "nothing" silently)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return text


def progress_enabled(no_progress: bool) -> bool:
    """Progress bars go to stderr, and only to a terminal: logs and tests stay clean."""
    return not no_progress and sys.stderr.isatty()


def check_output_file(option: str, path: str | Path, suffixes: Iterable[str]) -> Path:
    """A file that a command will write: a known suffix (any case), not a folder, not a
    symbolic link (writing through one would change a file elsewhere), and a parent that
    is a folder or can be created."""
    path = Path(path)
    allowed = sorted({s.lower() for s in suffixes})
    if path.suffix.lower() not in allowed:
        raise UsageError(f"{option} {str(path)!r}: the file name must end in "
                         f"{' or '.join(allowed)}")
    if path.is_symlink():
        raise UsageError(f"{option} {str(path)!r} is a symbolic link; refusing to write "
                         "through it (remove it or pick another name)")
    if path.is_dir():
        raise UsageError(f"{option} {str(path)!r} is a folder, not a file")
    check_parent(option, path)
    return path


def check_parent(option: str, path: Path) -> None:
    """The nearest existing ancestor of ``path`` must be a writable folder (the missing
    ones are created when the file is written)."""
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        if parent.is_symlink():  # a dangling link
            break
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError(f"{option} {str(path)!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {str(path)!r}: cannot write in {str(parent)!r} "
                         "(permission denied)")


def check_writable(option: str, path: str | Path) -> None:
    """:func:`check_parent`, then a trial write: the missing folders above ``path`` are
    created and a scratch file is written in its folder, then both are removed again
    (``os.access`` says yes to root everywhere, even under /proc or on a read-only mount)."""
    path = Path(path)
    check_parent(option, path)
    missing = []
    folder = path.parent
    while not folder.exists() and not folder.is_symlink() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    created: list[Path] = []
    doing = ""
    try:
        for folder in reversed(missing):
            doing = f"cannot create {str(folder)!r}"
            folder.mkdir()
            created.append(folder)
        doing = f"cannot write in {str(path.parent)!r}"
        with tempfile.TemporaryFile(dir=path.parent):
            pass
    except OSError as err:
        raise UsageError(f"{option} {str(path)!r}: {doing} ({err.strerror or err})") from None
    finally:
        for folder in reversed(created):
            try:
                folder.rmdir()
            except OSError:  # something else wrote in it meanwhile: leave it
                pass


def check_existing_folder(option: str, path: str | Path) -> None:
    """The folder of ``path`` must exist already: an option that names a file in a
    folder that is not there is most likely a typo, and creating it would hide it."""
    path = Path(path)
    if not path.parent.is_dir():
        raise UsageError(f"{option} {str(path)!r}: the folder {str(path.parent)!r} does not "
                         "exist (create it first, or pick a file in an existing folder)")
