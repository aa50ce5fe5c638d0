"""Errors that reach a user as one line: what was wrong, where, and what would do."""

from __future__ import annotations


class FsaEvolveError(Exception):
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
