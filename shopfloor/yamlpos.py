"""YAML loading that remembers where every node came from.

Everything in Shopfloor that reads YAML goes through :func:`load_yaml`, so any later
error (schema, cross reference, missing file) can be reported as ``file:line:col``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

Loc = tuple[str | int, ...]


@dataclass(frozen=True)
class Mark:
    file: str
    line: int  # 1-based
    column: int  # 1-based

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


@dataclass
class Positions:
    """Map from a data path (``("modules", "x", "functions", 3)``) to its source mark."""

    file: str
    marks: dict[Loc, Mark] = field(default_factory=dict)

    def find(self, loc: Loc) -> Mark:
        """The mark of ``loc`` or of its nearest ancestor that has one."""
        loc = tuple(loc)
        while loc:
            if loc in self.marks:
                return self.marks[loc]
            loc = loc[:-1]
        return self.marks.get((), Mark(self.file, 1, 1))


class YamlSyntaxError(ValueError):
    def __init__(self, where: str, message: str):
        self.where = where
        self.message = message
        super().__init__(f"{where}: {message}")


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (a silent override hides mistakes)."""


def _walk(node: yaml.Node, loc: Loc, out: dict[Loc, Mark], file: str, loader: _Loader) -> None:
    # setdefault: a mapping value keeps the mark of its key, which reads better in errors.
    m = node.start_mark
    out.setdefault(loc, Mark(file, m.line + 1, m.column + 1))
    if isinstance(node, yaml.MappingNode):
        _refuse_duplicates(node, file)
        loader.flatten_mapping(node)  # resolve YAML merge keys (<<: *anchor); own keys win
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            _walk_key(key_node, loc + (key,), out, file)
            _walk(value_node, loc + (key,), out, file, loader)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, loc + (i,), out, file, loader)


def _refuse_duplicates(node: yaml.MappingNode, file: str) -> None:
    """A silently overridden key hides mistakes; keys merged in with ``<<`` may be overridden."""
    seen: set = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge" or not isinstance(key_node, yaml.ScalarNode):
            continue
        if key_node.value in seen:
            m = key_node.start_mark
            raise YamlSyntaxError(
                f"{file}:{m.line + 1}:{m.column + 1}",
                f"duplicate key {key_node.value!r}; each key may appear once in a mapping",
            )
        seen.add(key_node.value)


def _walk_key(key_node: yaml.Node, loc: Loc, out: dict[Loc, Mark], file: str) -> None:
    km = key_node.start_mark
    out.setdefault(loc, Mark(file, km.line + 1, km.column + 1))


def load_yaml(text: str, file: str = "<string>") -> tuple[Any, Positions]:
    """Parse ``text``; return the plain data and the positions of its nodes."""
    loader = _Loader(text)
    loader.name = file
    try:
        node = loader.get_single_node()
        if node is None:
            return None, Positions(file)
        positions = Positions(file)
        _walk(node, (), positions.marks, file, loader)
        data = loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        m = exc.problem_mark or exc.context_mark
        where = f"{file}:{m.line + 1}:{m.column + 1}" if m else file
        raise YamlSyntaxError(where, f"YAML syntax error: {exc.problem or exc}") from None
    finally:
        loader.dispose()
    return data, positions


def load_yaml_file(path: str | Path) -> tuple[Any, Positions]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise YamlSyntaxError(str(path), f"cannot read: {exc.strerror}") from None
    return load_yaml(text, str(path))
