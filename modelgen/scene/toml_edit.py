"""Edit values of a TOML text in place, keeping its comments and layout.

:func:`set_values` replaces the value of ``key`` in table ``[table]`` (the text after ``=`` up
to the end of the value: a multi-line array included, a trailing comment kept), adds the key
at the end of its table when the table lacks it, and appends the table when the text lacks
it. The result is parsed again and must equal the original with exactly these values changed,
so a layout this editor does not understand (a dotted key ``arm1.q_rest = ...``, an inline
table ``arm1 = { ... }``) is refused instead of written wrong.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from modelgen.errors import NnvsicError

__all__ = ["set_values", "toml_array"]


def toml_array(values: Any, fmt: str = "{:.6f}") -> str:
    """A one-line TOML array of numbers, each written with ``fmt``."""
    return "[" + ", ".join(fmt.format(float(v)) for v in values) + "]"


@dataclass
class _Entry:
    table: str | None
    key: str
    value_start: int
    value_end: int
    line_end: int


def _skip_string(text: str, i: int) -> int:
    """Index just past the string that starts at ``text[i]`` (a quote)."""
    q = text[i]
    if text.startswith(q * 3, i):
        end = text.find(q * 3, i + 3)
        if end < 0:
            return len(text)
        end += 3
        while end < len(text) and text[end] == q:  # """"" ends with extra quotes
            end += 1
        return end
    j = i + 1
    while j < len(text) and text[j] not in (q, "\n"):
        if q == '"' and text[j] == "\\":
            j += 1
        j += 1
    return j + 1


def _line_end(text: str, i: int) -> int:
    j = text.find("\n", i)
    return len(text) if j < 0 else j + 1


def _scan(text: str) -> tuple[list[_Entry], dict[str, tuple[int, int]]]:
    """Key-value entries and table headers (name -> (header start, header line end))."""
    entries: list[_Entry] = []
    headers: dict[str, tuple[int, int]] = {}
    table: str | None = None
    i, n = 0, len(text)
    while i < n:
        while i < n and text[i] in " \t\r":
            i += 1
        if i >= n:
            break
        c = text[i]
        if c == "\n":
            i += 1
            continue
        if c == "#":
            i = _line_end(text, i)
            continue
        if c == "[":
            end = _line_end(text, i)
            head = text[i:end].split("#", 1)[0].strip()
            if head.startswith("[["):
                table = "[[" + head.strip("[] ") + "]]"
            else:
                table = head.strip("[] ").strip()
                headers[table] = (i, end)
            i = end
            continue
        eq = text.find("=", i)
        if eq < 0:
            break
        key = text[i:eq].strip()
        j = eq + 1
        while j < n and text[j] in " \t":
            j += 1
        start = j
        depth = 0
        last = j  # end of the value's last significant character
        while j < n:
            ch = text[j]
            if ch in "\"'":
                j = _skip_string(text, j)
                last = j
                continue
            if ch == "#":
                j = _line_end(text, j) - 1
                continue
            if ch == "\n":
                if depth == 0:
                    break
                j += 1
                continue
            if ch in "[{":
                depth += 1
            elif ch in "]}":
                depth -= 1
            if ch not in " \t\r":
                last = j + 1
            j += 1
        entries.append(_Entry(table, key, start, last, _line_end(text, j)))
        i = _line_end(text, j)
    return entries, headers


def set_values(text: str, edits: Mapping[tuple[str, str], str], label: str) -> str:
    """``text`` with each ``(table, key)`` set to the TOML value text ``edits[...]``.

    Raises
    ------
    NnvsicError
        When the result would not parse to the original with these values changed.
    """
    try:
        before = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise NnvsicError(f"{label}: malformed TOML: {exc}") from exc
    out = text
    for (table, key), value in edits.items():
        entries, headers = _scan(out)
        found = [e for e in entries if e.table == table and e.key == key]
        if found:
            e = found[0]
            out = out[:e.value_start] + value + out[e.value_end:]
        elif table in headers:
            in_table = [e for e in entries if e.table == table]
            at = in_table[-1].line_end if in_table else headers[table][1]
            prefix = "" if at == 0 or out[at - 1] == "\n" else "\n"
            out = out[:at] + prefix + f"{key} = {value}\n" + out[at:]
        else:
            sep = "" if out.endswith("\n\n") else ("\n" if out.endswith("\n") else "\n\n")
            out = out + sep + f"[{table}]\n{key} = {value}\n"
    expected = copy.deepcopy(before)
    for (table, key), value in edits.items():
        expected.setdefault(table, {})[key] = tomllib.loads(f"v = {value}")["v"]
    try:
        after = tomllib.loads(out)
    except tomllib.TOMLDecodeError:
        after = None
    if after != expected:
        where = ", ".join(f"[{t}] {k}" for t, k in edits)
        raise NnvsicError(f"{label}: cannot set {where} in place (write each as a "
                          "'key = value' line under its [table] header)")
    return out
