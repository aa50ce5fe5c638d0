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


class UserCodeError(FsaEvolveError):
    """A function of a user's task (its factory, world, skills or score) raised, or returned what
    it may not; the message names the task, the function and where in the user's file."""


def _user_frame(exc: BaseException) -> str:
    """`` (file, line N)`` of the innermost frame of ``exc`` outside this package (inside it if
    none is), or ''."""
    import os
    import traceback

    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    frames = traceback.extract_tb(exc.__traceback__)
    outside = [f for f in frames if not os.path.abspath(f.filename).startswith(package)]
    frame = (outside or frames or [None])[-1]
    return "" if frame is None else f" ({frame.filename}, line {frame.lineno})"


def user_code_error(task: str, function: str, exc: BaseException) -> UserCodeError:
    """``exc``, raised by ``function`` of task ``task``, as one line; a note a machine added on the
    way out (the state and skill that ran) is part of it."""
    notes = getattr(exc, "__notes__", None)
    doing = notes[0] if notes else function
    text = " ".join(str(exc).split())[:200]
    return UserCodeError(f"task '{task}': {doing} raised {type(exc).__name__}"
                         f"{': ' + text if text else ''}{_user_frame(exc)}")
