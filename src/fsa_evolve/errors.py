"""Errors that reach a user as one line: what was wrong, where, and what would do.

Every error of the package pickles whole (its message and its fields), whatever its
constructor takes, so one raised in a pool or Dask worker arrives in the main process as the
same error and the same one line.
"""

from __future__ import annotations

from typing import Any


def _rebuild(cls: type[BaseException], args: tuple, state: dict[str, Any]) -> BaseException:
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    return error


class PicklableError:
    """Mixin for exceptions: pickle the message and the fields, not the constructor's arguments
    (the default, which fails for a constructor whose parameters are not ``self.args``)."""

    def __reduce__(self) -> tuple:
        return _rebuild, (type(self), self.args, dict(self.__dict__))  # type: ignore[attr-defined]


class FsaEvolveError(PicklableError, Exception):
    """Base of every error the command line turns into a one-line message (exit 2)."""


class InputError(FsaEvolveError):
    """A file, argument or config was not acceptable.

    ``source`` names the file (or ``--flag``), ``where`` the place inside it
    (``states.grasp_1.params[0]``, ``line 3``) and ``what`` the problem.
    """

    def __init__(self, source: str, what: str, where: str = "") -> None:
        self.source = source
        self.where = where
        self.what = what
        place = f"{source}: {where}: " if where else f"{source}: "
        super().__init__(place + what)


class SkillError(FsaEvolveError):
    """A skill misbehaved at run time (an undeclared outcome, say)."""
