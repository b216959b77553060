"""Field-by-field check of a ctypes mirror against the C header it mirrors.

A ctypes ``Structure`` that mirrors a C struct (the binding's ``nnvsic_params``, input and
output; the compiled loop's ``nnsim_scenario`` and ``nnsim_plant_state``) must hold the same
fields, in the same order, at the same byte offsets, of the same sizes and kinds as the struct
the compiler lays out. :func:`check_mirror` holds it to that, in two steps:

1. the names: the header's ``typedef struct { ... } NAME;`` blocks are read by
   :func:`parse_structs` (a small parser of the declarations these headers use: a type name,
   declarators with ``*`` and ``[...]``, several declarators per line; anything else is
   refused with one line), and each mirrored struct's field names must be the header's, in
   its order;
2. the layout: a C program written from the header's fields is compiled against the same
   headers and flags as the library (``-DNNVSIC_FLOAT32`` for a single-precision build) and
   prints, per field, ``offsetof``, ``sizeof``, the size of one element and its kind
   (floating, signed or unsigned integer, struct, pointer); each must equal the mirror's
   ``Structure.field.offset``/``size`` and the ctypes element type. A nested struct (an
   ``nnvsic_sensor`` inside ``nnvsic_params``) is checked the same way, found through the
   field that holds it.

The first difference fails with one line naming the struct and the field, e.g.
``nnvsic_output.flags: offset 176 in runtime/include/nnvsic.h, 172 in the mirror``. Nothing
here lists a struct's fields: a field added to a header and not to its mirror fails by itself.
A passed check is remembered in ``<cache>/mirrors/`` under a digest of the headers, the
mirror's layout and the flags, so that a later call costs a hash.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import re
import subprocess
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from modelgen.errors import NnvsicError
from modelgen.resources import cache_dir

__all__ = ["HeaderField", "check_mirror", "mirror_layout", "parse_structs"]

_FLOAT_CODES = frozenset("fdg")
_SIGNED_CODES = frozenset("bhilq")
_UNSIGNED_CODES = frozenset("BHILQ")


@dataclass(frozen=True)
class HeaderField:
    """One field of a C struct as its header declares it.

    Attributes
    ----------
    name : str
    base : str
        The declared type name (``nnvsic_real``, ``int32_t``, ``nnvsic_sensor``...).
    pointer : bool
        Declared with ``*``.
    dims : int
        Array dimensions (``double x[2][3]``: 2).
    header : Path
        The file that declares it.
    """

    name: str
    base: str
    pointer: bool
    dims: int
    header: Path


_STRUCT = re.compile(r"typedef\s+struct\s*\w*\s*\{(?P<body>[^{}]*)\}\s*(?P<name>\w+)\s*;")
_FIRST = re.compile(r"^(?:(?:const|volatile)\s+)*(?:struct\s+|unsigned\s+|signed\s+)?"
                    r"(?P<base>\w+)\s+(?P<rest>.+)$", re.S)
_DECL = re.compile(r"^(?P<ptr>\**)\s*(?:const\s+)?(?P<name>\w+)\s*(?P<dims>(?:\[[^\[\]]+\]\s*)*)$")


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def parse_structs(header: Path) -> dict[str, list[HeaderField]]:
    """Every ``typedef struct { ... } NAME;`` of ``header``: NAME -> its fields, in order.

    Raises
    ------
    NnvsicError
        For a declaration the parser does not read (a nested struct body, a bit field, a
        function pointer): one line naming the struct and the declaration.
    """
    text = _strip_comments(header.read_text())
    out: dict[str, list[HeaderField]] = {}
    for m in _STRUCT.finditer(text):
        name = m["name"]
        fields: list[HeaderField] = []
        for decl in m["body"].split(";"):
            decl = " ".join(decl.split())
            if not decl:
                continue
            first = _FIRST.match(decl)
            if first is None or first["base"] in ("const", "volatile", "struct"):
                raise NnvsicError(f"{header}: {name}: the mirror check cannot read '{decl}'")
            for part in first["rest"].split(","):
                d = _DECL.match(part.strip())
                if d is None:
                    raise NnvsicError(f"{header}: {name}: the mirror check cannot read "
                                      f"'{decl}'")
                fields.append(HeaderField(d["name"], first["base"], bool(d["ptr"]),
                                          d["dims"].count("["), header))
        out[name] = fields
    return out


def _mirror_name(cls: type) -> str:
    return f"{cls.__module__}.{cls.__name__}"


def _element(t: Any) -> type:
    while issubclass(t, ctypes.Array):
        t = t._type_
    return t


def _kind(t: type) -> str:
    """``f`` floating, ``i`` signed, ``u`` unsigned, ``s`` struct, ``p`` pointer of ``t``."""
    if issubclass(t, ctypes.Structure):
        return "s"
    if issubclass(t, ctypes._Pointer) or t in (ctypes.c_void_p, ctypes.c_char_p):
        return "p"
    code = getattr(t, "_type_", "")
    if isinstance(code, str):
        if code in _FLOAT_CODES:
            return "f"
        if code in _SIGNED_CODES:
            return "i"
        if code in _UNSIGNED_CODES:
            return "u"
    raise NnvsicError(f"the mirror check has no kind for the ctypes type {t.__name__}")


@dataclass(frozen=True)
class _Row:
    struct: str
    field: str
    offset: int
    size: int
    elem: int
    kind: str


def _walk(top: Mapping[str, type], headers: Sequence[Path]
          ) -> tuple[dict[str, list[HeaderField]], dict[str, type]]:
    """The header fields of every struct reached from ``top``, and the mirror of each.

    Checks the names and their order on the way (step 1 of the module docstring).
    """
    parsed: dict[str, list[HeaderField]] = {}
    for h in headers:
        parsed.update(parse_structs(h))
    mirrors: dict[str, type] = {}
    pending = list(top.items())
    while pending:
        cname, cls = pending.pop(0)
        if cname in mirrors:
            if mirrors[cname] is not cls:
                raise NnvsicError(f"{cname}: two different mirrors of it")
            continue
        if cname not in parsed:
            raise NnvsicError(f"{cname}: no 'typedef struct {{...}} {cname};' in "
                              f"{', '.join(str(h) for h in headers)}")
        mirrors[cname] = cls
        fields = parsed[cname]
        where = fields[0].header if fields else cname
        ours = [f[0] for f in cls._fields_]  # type: ignore[attr-defined]
        theirs = [f.name for f in fields]
        for k in range(max(len(ours), len(theirs))):
            a = ours[k] if k < len(ours) else None
            b = theirs[k] if k < len(theirs) else None
            if a == b:
                continue
            if b is not None and b not in ours:
                raise NnvsicError(f"{cname}.{b}: in {where} but not in the mirror "
                                  f"{_mirror_name(cls)}")
            if a is not None and a not in theirs:
                raise NnvsicError(f"{cname}.{a}: in the mirror {_mirror_name(cls)} but not in "
                                  f"{where}")
            raise NnvsicError(f"{cname}.{b}: field {k + 1} of {where}, but the mirror "
                              f"{_mirror_name(cls)} has '{a}' there (another order)")
        for hf, (fname, ftype) in zip(fields, cls._fields_, strict=True):  # type: ignore[attr-defined]
            elem = _element(ftype)
            if hf.base in parsed and not hf.pointer:
                if not issubclass(elem, ctypes.Structure):
                    raise NnvsicError(f"{cname}.{fname}: a {hf.base} in {where}, a "
                                      f"{elem.__name__} in the mirror")
                pending.append((hf.base, elem))
    return {k: parsed[k] for k in mirrors}, mirrors


def mirror_layout(top: Mapping[str, type], headers: Sequence[Path]) -> list[_Row]:
    """The mirror's rows (struct, field, offset, size, element size, kind) of every field.

    The last row of each struct is its ``sizeof`` (field ``""``).
    """
    return _layout(_walk(top, headers)[1])


def _layout(mirrors: Mapping[str, type]) -> list[_Row]:
    rows = []
    # the structs found last (the innermost) first: a difference is named where it is
    for cname, cls in reversed(list(mirrors.items())):
        for fname, ftype in cls._fields_:  # type: ignore[attr-defined]
            desc = getattr(cls, fname)
            elem = _element(ftype)
            rows.append(_Row(cname, fname, desc.offset, desc.size, ctypes.sizeof(elem),
                             _kind(elem)))
        rows.append(_Row(cname, "", 0, ctypes.sizeof(cls), 0, "s"))
    return rows


def _program(fields: Mapping[str, list[HeaderField]], includes: Sequence[str]) -> str:
    """C that prints ``struct field offset size elem kind`` per field, then ``struct - 0 size``."""
    structs = set(fields)
    lines = ["#include <stddef.h>", "#include <stdio.h>",
             *(f'#include "{h}"' for h in includes),
             "static int kind_of(int floating, int negative) {",
             "    return floating ? 'f' : (negative ? 'i' : 'u');", "}",
             "int main(void) {"]
    for cname, flist in fields.items():
        var = f"v_{cname}"
        lines.append(f"    static {cname} {var};")
        for f in flist:
            elem = f"{var}.{f.name}" + "[0]" * f.dims
            if f.pointer:
                kind = "'p'"
            elif f.base in structs:
                kind = "'s'"
            else:
                lines.append(f"    {elem} = 0.5; {{ int fl = {elem} != 0; {elem} = -1; "
                             f"int neg = {elem} < 0; int k_{f.name} = kind_of(fl, neg);")
                kind = f"k_{f.name}"
            line = (f'printf("{cname} {f.name} %lu %lu %lu %c\\n", '
                    f"(unsigned long)offsetof({cname}, {f.name}), "
                    f"(unsigned long)sizeof({var}.{f.name}), (unsigned long)sizeof({elem}), "
                    f"(char){kind});")
            lines.append(f"    {line}" + (" }" if kind.startswith("k_") else ""))
        lines.append(f'    printf("{cname} - 0 %lu 0 s\\n", (unsigned long)sizeof({cname}));')
    lines += ["    return 0;", "}", ""]
    return "\n".join(lines)


def _compile_and_run(source: str, include_dirs: Sequence[Path], defines: Sequence[str],
                     cc: str) -> list[_Row]:
    with tempfile.TemporaryDirectory(prefix="nnvsic-mirror-") as tmp:
        src = Path(tmp) / "mirror_check.c"
        exe = Path(tmp) / "mirror_check"
        src.write_text(source)
        cmd = [cc, "-std=c99", "-w", *defines, *(f"-I{d}" for d in include_dirs), str(src),
               "-o", str(exe)]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        except OSError as exc:
            raise NnvsicError(f"the mirror check needs a C compiler ({cc}): {exc}") from exc
        if proc.returncode != 0:
            raise NnvsicError("the mirror check's C program did not compile: "
                              f"{(proc.stderr or proc.stdout).strip().splitlines()[0]}")
        run = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
    rows = []
    for line in run.stdout.splitlines():
        s, f, off, size, elem, kind = line.split()
        rows.append(_Row(s, "" if f == "-" else f, int(off), int(size), int(elem), kind))
    return rows


_KIND_NAMES = {"f": "floating", "i": "signed integer", "u": "unsigned integer",
               "s": "struct", "p": "pointer"}


def check_mirror(top: Mapping[str, type], headers: Sequence[Path], *,
                 include_dirs: Sequence[Path], includes: Sequence[str],
                 defines: Sequence[str] = (), cc: str | None = None) -> None:
    """Hold the ctypes mirrors ``top`` (C struct name -> Structure) to ``headers``.

    Parameters
    ----------
    top
        The mirrored structs by C name; the structs they hold are found through their fields.
    headers
        The files whose ``typedef struct`` blocks are parsed for the names.
    include_dirs, includes, defines
        What the C program is compiled with: ``-I`` folders, the ``#include`` lines, and
        ``-D`` flags (the library's precision).
    cc
        The compiler (default ``$CC``, else ``cc``).

    Raises
    ------
    NnvsicError
        At the first difference: one line naming the struct and the field.
    """
    cc = cc or os.environ.get("CC", "cc")
    fields, mirrors = _walk(top, headers)
    ours = _layout(mirrors)
    h = hashlib.sha256()
    for path in [*headers, *sorted(p for d in include_dirs for p in Path(d).glob("*.h"))]:
        h.update(str(path).encode())
        h.update(path.read_bytes())
    h.update(repr((ours, list(includes), list(defines), cc)).encode())
    stamp = cache_dir() / "mirrors" / f"{h.hexdigest()[:32]}.ok"
    if stamp.is_file():
        return
    theirs = {(r.struct, r.field): r for r in
              _compile_and_run(_program(fields, includes), include_dirs, defines, cc)}
    for r in ours:
        c = theirs[(r.struct, r.field)]
        where = fields[r.struct][0].header if fields[r.struct] else r.struct
        name = f"{r.struct}.{r.field}" if r.field else f"sizeof({r.struct})"
        if r.field and c.kind != r.kind:
            raise NnvsicError(f"{name}: {_KIND_NAMES[c.kind]} in {where}, "
                              f"{_KIND_NAMES[r.kind]} in the mirror")
        for what, a, b in (("size", c.size, r.size), ("element size", c.elem, r.elem),
                           ("offset", c.offset, r.offset)):
            if a != b:
                raise NnvsicError(f"{name}: {what} {a} in {where}, {b} in the mirror")
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text("")
