"""Helpers of the pure-Python layer: studies written as dictionaries (to TOML) and archive
tables as pandas DataFrames. Imported lazily by synergy/__init__.py."""
from __future__ import annotations

import math
from typing import Any, Mapping

_BARE = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")


def _key(k: str) -> str:
    return k if k and set(k) <= _BARE else _string(k)


def _string(s: str) -> str:
    out = ['"']
    for ch in s:
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append("\\u%04x" % ord(ch))
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"{where}: {v!r}: a study value must be finite")
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    # numpy scalars and the like
    if hasattr(v, "item"):
        return _value(v.item(), where)
    raise ValueError(f"{where}: {type(v).__name__}: a study value is a number, bool, string or list")


def study_toml(study: Mapping[str, Any]) -> str:
    """A study given as a dictionary, e.g. {"study": {"name": ...}, "sources": [{...}], "fit": {...},
    "sweep": {...}}, written as the TOML text `synergy sweep` reads (docs/study.md)."""
    if not isinstance(study, Mapping):
        raise TypeError("a study is a dict of tables")
    lines: list[str] = []
    for table, body in study.items():
        if isinstance(body, (list, tuple)) and all(isinstance(e, Mapping) for e in body):
            for entry in body:
                lines.append(f"[[{_key(table)}]]")
                for k, v in entry.items():
                    lines.append(f"{_key(k)} = {_value(v, f'{table}.{k}')}")
                lines.append("")
        elif isinstance(body, Mapping):
            _table(lines, [table], body)
        else:
            raise ValueError(f"{table}: a study's top level holds tables ([study], [fit], …) and [[sources]]")
    return "\n".join(lines) + "\n"


def _table(lines: list[str], path: list[str], body: Mapping[str, Any]) -> None:
    lines.append("[" + ".".join(_key(p) for p in path) + "]")
    nested = []
    for k, v in body.items():
        if isinstance(v, Mapping):
            nested.append((k, v))
        else:
            lines.append(f"{_key(k)} = {_value(v, '.'.join(path + [k]))}")
    lines.append("")
    for k, v in nested:
        _table(lines, path + [k], v)
