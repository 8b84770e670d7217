"""Reading YAML that a person wrote: duplicate keys are an error, not "the last one wins".

PyYAML's ``safe_load`` keeps the last of two equal keys and drops the first without a word, so a
config with ``width_px: 320`` and, further down, ``width_px: 400`` (or two ``sim:`` sections)
runs with half of what its author wrote. :func:`load_yaml` reads like ``yaml.safe_load`` and
raises :class:`DuplicateKeyError` (a ``yaml.YAMLError``) naming the key and the lines of both.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

__all__ = ["DuplicateKeyError", "UniqueKeySafeLoader", "load_yaml"]

# The tag of YAML's merge key (``<<: *defaults``): merged keys that a mapping then sets again
# are the merge's intended use, not duplicates.
_MERGE_TAG = "tag:yaml.org,2002:merge"


class DuplicateKeyError(yaml.YAMLError):
    """A mapping sets the same key twice.

    Attributes
    ----------
    key : str
        The dotted path of the key (``"sim.width_px"``).
    line, first_line : int
        1-based lines of the second and of the first occurrence.
    section : bool
        Whether the repeated value is a mapping (a repeated section such as ``sim:``).
    """

    def __init__(self, key: str, line: int, first_line: int, *, section: bool = False) -> None:
        self.key = key
        self.line = line
        self.first_line = first_line
        self.section = section
        what = "section" if section else "key"
        super().__init__(
            f"line {line}: duplicate {what} {key!r} (first at line {first_line}); "
            "YAML would keep only the last one, so write it once"
        )


class UniqueKeySafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping with two equal keys.

    Keys are compared as the Python values they load to, so ``1`` and ``true`` (equal in a
    dict) or ``a`` and ``"a"`` are duplicates too. The check walks the composed document
    before construction, so it sees each mapping as written (before ``<<`` merges are flattened
    into it) and knows the dotted path of every key.
    """

    def construct_document(self, node: Node) -> Any:
        self._check_unique(node, "", set())
        return super().construct_document(node)

    def _check_unique(self, node: Node, prefix: str, seen: set[int]) -> None:
        if id(node) in seen:  # an alias of a node already checked (and maybe recursive)
            return
        seen.add(id(node))
        if isinstance(node, SequenceNode):
            for i, item in enumerate(node.value):
                self._check_unique(item, f"{prefix}[{i}]", seen)
            return
        if not isinstance(node, MappingNode):
            return
        first: dict[Any, int] = {}
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG or not isinstance(key_node, ScalarNode):
                # Merges and complex keys (a mapping as a key) do not appear in config files.
                self._check_unique(value_node, prefix, seen)
                continue
            key = self.construct_object(key_node)
            name = f"{prefix}.{key}" if prefix else str(key)
            line = key_node.start_mark.line + 1
            try:
                earlier = first.get(key)
            except TypeError:  # an unhashable key: construction reports it as usual
                self._check_unique(value_node, name, seen)
                continue
            if earlier is not None:
                section = isinstance(value_node, MappingNode)
                raise DuplicateKeyError(name, line, earlier, section=section)
            first[key] = line
            self._check_unique(value_node, name, seen)


def load_yaml(text: str) -> Any:
    """Parse YAML ``text`` like ``yaml.safe_load``, refusing duplicate keys.

    Raises
    ------
    DuplicateKeyError
        If a mapping sets a key twice (the message names the key and both lines).
    yaml.YAMLError
        For any other YAML error.
    """
    # yaml.load with a SafeLoader subclass is as safe as yaml.safe_load.
    return yaml.load(text, Loader=UniqueKeySafeLoader)
