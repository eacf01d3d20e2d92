"""The errors nrc raises. Each carries a sentence a user can act on; ``cli.py`` prints it.

Exit codes (see ``cli.py``): a :class:`SpecError` or :class:`UsageError` is a bad input (2);
:class:`Diverged` is a run that failed (1).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class NrcError(Exception):
    """Base of every error nrc raises on purpose."""

    exit_code = 1


class UsageError(NrcError):
    """The command line asked for something that cannot be done (unknown entry, bad flag value)."""

    exit_code = 2


class SpecError(NrcError):
    """A spec or suite file is invalid. ``problems`` holds one sentence per problem, each
    already prefixed with the file and the dotted location (``configs/x.yaml: method.lr: ...``)."""

    exit_code = 2

    def __init__(self, problems: list[str]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class UnknownName(UsageError, KeyError):
    """A registry lookup for a name that is not registered."""

    def __init__(self, family: str, name: str, known: Iterable[str]) -> None:
        self.family, self.name, self.known = family, name, sorted(known)
        super().__init__(f"unknown {family} {name!r}{did_you_mean(name, self.known)}")

    def __str__(self) -> str:  # KeyError would quote the message
        return self.args[0]


class NoClosedForm(NrcError):
    """A plant has no closed-form inverse kinematics for the requested task."""


class Diverged(NrcError):
    """A run produced non-finite or exploding values; its metrics cannot be trusted."""


class Stalled(NrcError):
    """A run stopped making progress (its loop would never end): the plant is never moved, or
    never seen."""


class RunFolderError(NrcError):
    """A saved run folder cannot be read back: a file is missing, unreadable or corrupt."""

    exit_code = 2

    def __init__(self, path, problem: str) -> None:
        self.path, self.problem = path, problem
        super().__init__(f"{path}: {problem}")


class SweepFolderError(RunFolderError):
    """A sweep folder's sweep.json or sweep.jsonl cannot be read back, or is damaged."""


def did_you_mean(name: str, known: Iterable[str], *, list_all: bool = True) -> str:
    """The tail of an error sentence: ``" (did you mean 'arm3'?); valid: a, b"``."""
    known = sorted(known)
    close = difflib.get_close_matches(str(name), known, n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    if list_all and known:
        hint += "; valid: " + ", ".join(known)
    return hint
