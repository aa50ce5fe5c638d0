"""Reading users' files so that every failure is an ``InputError`` naming the file (and line).

Every reader is bounded: it takes only regular files (a FIFO, a device or a directory is
refused before it is opened for reading, so ``/dev/zero`` cannot fill the memory and a FIFO
cannot hang the command), reads at most its limit plus one byte, and refuses what is longer.
YAML and JSON documents are refused when they nest deeper than ``MAX_DEPTH``, and YAML
mappings when a key appears twice (YAML says keys are unique; PyYAML would keep the last).
"""

from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path
from typing import Any, Iterator

import yaml

from fsa_evolve.errors import InputError

MAX_TEXT = 1 << 20  # FSA, automaton and config files: 1 MiB
MAX_RUN_FILE = 64 << 20  # checkpoints and a run's records: 64 MiB
MAX_DEPTH = 64  # nesting of lists and mappings in a YAML or JSON document
MAX_LINE = 4096  # characters in a line of a streamed text file (sensor CSV)


def _open_regular(path: str | Path, what: str) -> int:
    """A read-only descriptor of ``path``, which must be a regular file."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # O_NONBLOCK: a FIFO does not hang the open
    except OSError as exc:
        raise InputError(str(path), f"cannot read the {what}: {exc.strerror}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = "a directory" if stat.S_ISDIR(mode) else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) \
            else "a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a regular file"
        raise InputError(str(path), f"cannot read the {what}: it is {kind}, not a regular file")
    os.set_blocking(fd, True)
    return fd


def read_bytes(path: str | Path, *, limit: int, what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes."""
    fd = _open_regular(path, what)
    try:
        with os.fdopen(fd, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise InputError(str(path), f"cannot read the {what}: {exc.strerror}") from None
    if len(data) > limit:
        raise InputError(str(path), f"the {what} has more than {_size(limit)}, the most it may have")
    return data


def _size(n: int) -> str:
    return f"{n >> 20} MiB" if n >= 1 << 20 and n % (1 << 20) == 0 else f"{n} bytes"


def read_text(path: str | Path, *, what: str = "file", limit: int = MAX_TEXT) -> str:
    data = read_bytes(path, limit=limit, what=what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(str(path), f"cannot read the {what}: it is not UTF-8 text") from None


def text_lines(path: str | Path, *, what: str = "file", limit: int = MAX_LINE) -> Iterator[tuple[int, str]]:
    """(line number, line) of a regular text file, streamed; a line longer than ``limit``
    characters is refused, so a file without newlines cannot fill the memory."""
    fd = _open_regular(path, what)
    with os.fdopen(fd, "r", encoding="utf-8", errors="replace", newline="") as handle:
        for number in range(1, 1 << 62):
            try:
                line = handle.readline(limit + 1)
            except OSError as exc:
                raise InputError(str(path), f"cannot read the {what}: {exc.strerror}") from None
            if not line:
                return
            if len(line) > limit and not line.endswith("\n"):
                raise InputError(str(path), f"a line longer than {limit} characters", f"line {number}")
            yield number, line


# --- YAML ---------------------------------------------------------------------------------------


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses nesting deeper than MAX_DEPTH and a key given twice."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.MarkedYAMLError(problem=f"nested deeper than {MAX_DEPTH} levels",
                                           problem_mark=self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, yaml.Node] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: SafeConstructor says so below
                    continue
                if first is not None:
                    raise yaml.MarkedYAMLError(problem=f"the key {key!r} appears twice (first on line "
                                                       f"{first.start_mark.line + 1})",
                                               problem_mark=key_node.start_mark)
                seen[key] = key_node
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str, source: str) -> Any:
    """The document in ``text``; bad YAML is an InputError naming ``source`` and the line."""
    try:
        return yaml.load(text, Loader=_BoundedLoader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(source, f"not valid YAML ({problem})", where) from None
    except RecursionError:  # not reached within MAX_DEPTH; a guard all the same
        raise InputError(source, f"not valid YAML (nested deeper than {MAX_DEPTH} levels)") from None


def read_yaml(path: str | Path, *, what: str = "file") -> Any:
    return parse_yaml(read_text(path, what=what), str(path))


# --- JSON ---------------------------------------------------------------------------------------

_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)


def json_depth(text: str) -> int:
    """How deep the lists and objects of a JSON text nest (brackets inside strings ignored)."""
    import numpy as np

    stripped = _JSON_STRING.sub("", text).encode("utf-8", "replace")
    codes = np.frombuffer(stripped, dtype=np.uint8)
    steps = (codes == ord("[")).astype(np.int64) + (codes == ord("{")) - (codes == ord("]")) - (codes == ord("}"))
    return int(np.cumsum(steps).max(initial=0))


def parse_json(text: str, source: str, what: str = "file") -> Any:
    if json_depth(text) > MAX_DEPTH:
        raise InputError(source, f"not a valid {what}: JSON nested deeper than {MAX_DEPTH} levels")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(source, f"not a valid {what}: invalid JSON at line {exc.lineno}, column {exc.colno} "
                         f"({exc.msg})") from None
