"""Strict YAML reading for every venosus input file (networks, scenarios, sweeps).

PyYAML's safe loader, except that a key given twice in one mapping is an error (not "the last
wins"). Every problem is a one-line :class:`~venosus.errors.InputError` naming the file, the kind of
file, and the line where YAML gives one.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from venosus.errors import InputError
from venosus.io.text import read_text


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader, but a key given twice in one mapping is an error, not the last wins."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:  # the keys written here, before merges ("<<") are applied
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # unhashable: let PyYAML report it
                    continue
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key '{key}' is given twice (first on line {first.line + 1})",
                        key_node.start_mark)
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep)


def load_yaml(path: str | Path, kind: str) -> object:
    """The YAML document of ``path``; ``kind`` names the file in messages ("network file", "scenario file")."""
    text = read_text(path, kind, encoding="utf-8")
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow (e.g. NUL)
        char = exc.character if isinstance(exc.character, int) else ord(exc.character)
        line = text.count("\n", 0, exc.position) + 1
        raise InputError(f"{path}: the {kind} is not valid YAML (line {line}): character #x{char:04x} is not allowed "
                         f"in a YAML file") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = " ".join(str(getattr(exc, "problem", None) or exc).split())
        raise InputError(f"{path}: the {kind} is not valid YAML{where}: {problem}") from None
    except RecursionError:
        raise InputError(f"{path}: the {kind} is not valid YAML: nested too deeply") from None
