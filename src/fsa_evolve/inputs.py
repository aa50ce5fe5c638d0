"""Reading users' files so that every failure is an ``InputError`` naming the file (and line)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from fsa_evolve.errors import InputError


def read_text(path: str | Path, *, what: str = "file") -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(str(path), f"cannot read the {what}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(str(path), f"cannot read the {what}: it is not UTF-8 text") from None


def read_yaml(path: str | Path) -> Any:
    text = read_text(path)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(str(path), f"not valid YAML ({problem})", where) from None
