"""One place for railcyc's errors and the input checks every public entry point uses.

Every message names the key or argument, the value given and what is allowed, so that a user can
fix a case file without reading the code.
"""

from __future__ import annotations

import enum
import math
import numbers
from typing import Optional

__all__ = [
    "CaseError",
    "DivergenceError",
    "RunFolderInUseError",
    "RunIOError",
    "ExitCode",
    "check_finite_number",
    "check_count",
    "check_bool",
    "check_choice",
]


class ExitCode(enum.IntEnum):
    """The exit codes of every ``railcyc`` command (the README and ``railcyc --help`` list them)."""

    DONE = 0
    SWEEP_CASES_FAILED = 1  #: a sweep finished, but some of its cases failed
    BAD_INPUT = 2  #: the message names the key or argument, the value and what is allowed
    DIVERGED = 3  #: the message says when and in which quantity
    IO_ERROR = 4  #: disk full, permissions, a damaged file
    FOLDER_IN_USE = 5  #: the run folder is held by another railcyc process
    INTERNAL_ERROR = 70  #: a bug: the traceback goes to DIR/error.log
    INTERRUPTED = 130  #: Ctrl-C; what completed is saved


EXIT_CODE_MEANINGS = {
    ExitCode.DONE: "done",
    ExitCode.SWEEP_CASES_FAILED: "a sweep finished, but some of its cases failed",
    ExitCode.BAD_INPUT: "bad input: the message names the key or argument, the value and what "
    "is allowed",
    ExitCode.DIVERGED: "the run diverged",
    ExitCode.IO_ERROR: "an I/O error: disk full, permissions, a damaged file",
    ExitCode.FOLDER_IN_USE: "the run folder is in use by another railcyc process",
    ExitCode.INTERNAL_ERROR: "an internal error",
    ExitCode.INTERRUPTED: "interrupted; what completed is saved",
}


class CaseError(ValueError):
    """A case key or function argument with a value that is not allowed."""


class DivergenceError(RuntimeError):
    """A run whose state became non-finite or ran away; the message says when and what."""


class RunFolderInUseError(RuntimeError):
    """A run folder already held by another railcyc process (the message names both)."""


class RunIOError(OSError):
    """Writing or reading a run's files failed (disk full, permissions, a device error).

    The message is one line: what was being done, on which file, and the system's reason.
    """

    def __init__(self, message: str, errno_: Optional[int] = None) -> None:
        super().__init__(message)
        self.message = message
        self.errno = errno_

    def __str__(self) -> str:
        return self.message

    @classmethod
    def from_os_error(cls, doing: str, error: OSError) -> "RunIOError":
        if isinstance(error, RunIOError):
            return error
        reason = error.strerror or str(error) or type(error).__name__
        where = f" ({error.filename})" if error.filename else ""
        return cls(f"{doing}: {reason}{where}", error.errno)


def _describe_range(low, high, low_inclusive, high_inclusive) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>=' if low_inclusive else '>'} {low:g}")
    if high is not None:
        parts.append(f"{'<=' if high_inclusive else '<'} {high:g}")
    return "a finite number" + (" " + " and ".join(parts) if parts else "")


def check_finite_number(
    name: str,
    value,
    low: Optional[float] = None,
    high: Optional[float] = None,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> float:
    """Return ``value`` as float, or raise CaseError naming ``name``, the value and the range."""
    allowed = _describe_range(low, high, low_inclusive, high_inclusive)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise CaseError(f"{name} = {value!r}: expected {allowed}")
    value = float(value)
    bad = not math.isfinite(value)
    if low is not None and (value < low or (value == low and not low_inclusive)):
        bad = True
    if high is not None and (value > high or (value == high and not high_inclusive)):
        bad = True
    if bad:
        raise CaseError(f"{name} = {value!r}: expected {allowed}")
    return value


def check_count(name: str, value, low: int = 0, high: Optional[int] = None) -> int:
    """Return ``value`` as int, or raise CaseError unless it is an integer in [low, high]."""
    allowed = f"an integer >= {low}" + (f" and <= {high}" if high is not None else "")
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise CaseError(f"{name} = {value!r}: expected {allowed}")
    count = int(value)
    if count < low or (high is not None and count > high):
        raise CaseError(f"{name} = {value!r}: expected {allowed}")
    return count


def check_bool(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise CaseError(f"{name} = {value!r}: expected true or false")
    return value


def check_choice(name: str, value, allowed) -> str:
    if value not in allowed:
        listed = ", ".join(repr(a) for a in allowed)
        raise CaseError(f"{name} = {value!r}: expected one of {listed}")
    return value


def check_entry_kind(name: str, entry: dict, allowed, default=None) -> str:
    """The ``kind`` of the entry ``name`` of an array of tables (``excitation.rail[0]``): one of
    ``allowed``, or ``default`` where the entry gives none; with ``default`` None an entry
    must give it."""
    if "kind" not in entry:
        if default is None:
            listed = ", ".join(repr(a) for a in allowed)
            raise CaseError(f"{name}.kind is missing: give kind = one of {listed}")
        return default
    return check_choice(f"{name}.kind", entry["kind"], allowed)
