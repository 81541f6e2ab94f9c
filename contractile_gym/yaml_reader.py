"""The bounded YAML reader of every config file (run configs, agent, sweep and zoo files).

A config is a few hundred bytes to a few kB, so anything far larger, nested far deeper or
expanding to far more values through aliases is refused before it costs memory or time.
The loader is PyYAML's SafeLoader (no Python objects), reads ``1e3`` as a float (YAML
1.2) and refuses duplicate keys.  Every problem is a
:class:`~contractile_gym.checks.ParameterError` naming the file and, where it can, the line.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from contractile_gym.checks import ParameterError

__all__ = ["MAX_DEPTH", "MAX_FILE_BYTES", "MAX_NODES", "parse_yaml", "read_yaml"]

MAX_FILE_BYTES = 1_000_000  # a config file is a few hundred bytes to a few kB
MAX_DEPTH = 32  # nesting of mappings and lists (a config needs 4)
MAX_NODES = 100_000  # values of the document once every alias is expanded


class BoundedLoader(yaml.SafeLoader):
    """SafeLoader that reads ``1e3`` as a float (YAML 1.2), refuses duplicate keys, and
    bounds the work a small file can ask for: the nesting depth (MAX_DEPTH) and the
    number of values once aliases are expanded (MAX_NODES; a "billion laughs" file of
    nested anchors is refused before anything is built from it)."""

    _depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise ParameterError(f"nested more than {MAX_DEPTH} levels deep (line "
                                     f"{mark.line + 1})")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_document(self, node):
        check_expanded_size(node)
        return super().construct_document(node)


def check_expanded_size(root: yaml.Node) -> None:
    """Count the values of ``root`` with every alias expanded (memoised per node, so the
    count itself is cheap); refuse more than MAX_NODES."""
    sizes: dict[int, int] = {}

    def size(node: yaml.Node, depth: int) -> int:
        known = sizes.get(id(node))
        if known is not None:
            return known
        if depth > MAX_DEPTH:  # a cycle through a recursive alias
            raise ParameterError(f"nested more than {MAX_DEPTH} levels deep (line "
                                 f"{node.start_mark.line + 1})")
        n = 1
        if isinstance(node, yaml.SequenceNode):
            n += sum(size(child, depth + 1) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            n += sum(size(k, depth + 1) + size(v, depth + 1) for k, v in node.value)
        if n > MAX_NODES:
            raise ParameterError(f"the document expands to more than {MAX_NODES} values once "
                                 f"its aliases are expanded (line {node.start_mark.line + 1}): "
                                 f"refused")
        sizes[id(node)] = n
        return n

    size(root, 0)


def _construct_int(loader: BoundedLoader, node: yaml.ScalarNode) -> int:
    try:
        return loader.construct_yaml_int(node)
    except ValueError:  # Python's limit on the digits of an integer read from text
        raise ParameterError(f"an integer of {len(node.value)} characters (line "
                             f"{node.start_mark.line + 1}) is too large for any value of a "
                             "config") from None


def _construct_mapping(loader: BoundedLoader, node: yaml.MappingNode, deep: bool = False
                       ) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            line = key_node.start_mark.line + 1
            raise ParameterError(f"duplicate key {key!r} (line {line})")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


BoundedLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)
BoundedLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                              _construct_mapping)
BoundedLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*\.?[0-9_]*|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML config file; a missing, oversized or unparseable file raises
    :class:`~contractile_gym.checks.ParameterError`."""
    path = Path(path)
    name = str(path)
    try:
        with path.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as err:
        raise ParameterError(f"cannot read config file {name!r}: {err.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ParameterError(f"config file {name!r} is larger than {MAX_FILE_BYTES} bytes: "
                             f"not a config")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ParameterError(f"config file {name!r} is not UTF-8 text (byte {err.start}): "
                             f"not a YAML file") from None
    return parse_yaml(text, f"config file {name!r}")


def parse_yaml(text: str, what: str = "config") -> Any:
    """Parse YAML text with the bounded loader; errors are ParameterErrors naming ``what``."""
    try:
        return yaml.load(text, Loader=BoundedLoader)  # a SafeLoader subclass
    except ParameterError as err:
        raise ParameterError(f"{what}: {err}") from None
    except yaml.YAMLError as err:
        raise ParameterError(f"{what} is not valid YAML: {err}") from None
    except RecursionError:
        raise ParameterError(f"{what}: nested too deeply to parse") from None
