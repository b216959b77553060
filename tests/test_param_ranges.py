"""The one table of parameter ranges (modelgen/param_ranges.py) against everything that checks.

Every entry of :data:`RANGES`, at its boundary values and just beyond them (and NaN, +-Inf,
and the values a sign or a flag must not take), goes to

- the Python check (:func:`modelgen.cycle_layout.check_params`),
- the C library (``nnvsic_check_params``, whose checks are generated from the table),
- the Python twin (``ReferenceController.params`` / ``.runtime``, as ``nnvsic_set_params``),
- the C binding (``Controller.params`` / ``apply_params``, through ``nnvsic_set_params``),
- the TOML schema, for the entries a config field sets one to one,
- ``--param`` (``_params`` and :func:`configure_controller`), for the params vector, and
  ``--set`` for the scenario fields that become parameters (``f_d``, ``mass_estimate``);

every one of them must give the same verdict.
"""

from __future__ import annotations

import copy
import ctypes
import dataclasses
import json
import math
import re
import tomllib
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from modelgen.binding import Controller, fill_params
from modelgen.cli.args import parse_params
from modelgen.config import DEFAULT_CONFIG, parse_config
from modelgen.cycle_layout import RuntimeParams, check_params, runtime_params
from modelgen.errors import NnvsicError
from modelgen.param_names import DEPRECATED, PARAM_SOURCES
from modelgen.param_ranges import BY_NAME, INT32_MAX, RANGES, Range, cycle_slice, is_cycle
from modelgen.reference.controller import ReferenceController
from modelgen.sim.loop import configure_controller
from modelgen.sim.scenarios import apply_overrides, make_scenario

NAN, INF = math.nan, math.inf


@pytest.fixture(scope="module")
def both() -> tuple[Controller, ReferenceController]:
    """The C binding and the Python twin of the default scene (method CIC)."""
    return Controller.from_config(method="cic"), ReferenceController.from_config(method="cic")


def _candidates(r: Range, current: np.ndarray, upper: np.ndarray | None) -> list[float]:
    """Boundary values of entry ``r`` and values just beyond them."""
    if r.kind == "sign":
        return [-1.0, 1.0, 0.0, 0.5, -1.5, NAN]
    if r.kind == "flag":
        return [0.0, 1.0, 0.5, -1.0, 2.0, NAN]
    if r.kind == "int":
        return [r.lo, r.lo - 1, r.hi, 7.0, -5.0]  # hi + 1 does not fit the C int32
    if r.kind == "int_order":  # an int32 switch at most its bound (ft.tare_at_reset)
        assert upper is not None and float(np.min(upper)) >= r.hi
        return [r.lo, r.hi, r.lo - 1, r.hi + 1]
    if r.kind == "order":
        assert upper is not None
        u = float(np.min(upper))
        return [u, float(np.nextafter(u, INF)), u + 1.0, NAN, -INF]
    out = [NAN, INF, -INF, float(np.ravel(current)[0])]
    for b, away in ((r.lo, -INF), (r.hi, INF)):
        if math.isfinite(b):
            out += [b, float(np.nextafter(b, away))]
    if not math.isfinite(r.lo) and not math.isfinite(r.hi):
        out += [-1e300, 1e300]
    return out


def _with(rt: RuntimeParams, lay: Any, name: str, value: float) -> RuntimeParams:
    """``rt`` with every value of entry ``name`` (sensor 1's for the sensors) set."""
    rt = copy.deepcopy(rt)
    if is_cycle(BY_NAME[name]):
        cycle = rt.cycle.copy()
        cycle[cycle_slice(name, lay.params.offsets,
                          {f.name: f.size for f in lay.params.fields})] = value
        return dataclasses.replace(rt, cycle=cycle)
    if name == "x_o0":
        return dataclasses.replace(rt, x_o0=np.full(6, value))
    if name == "vsic_K0":
        return dataclasses.replace(rt, vsic_k0=value)
    struct, field = name.split(".", 1)
    if struct == "ft":
        ft = dict(rt.ft)
        ft[field] = int(value) if isinstance(ft[field], int) else value
        return dataclasses.replace(rt, ft=ft)
    if name.startswith("sensor.payload_"):
        mass, com = rt.payloads[0]
        first = ((value, com) if field == "payload_mass"
                 else (mass, np.full(np.size(com), value)))
        return dataclasses.replace(rt, payloads=(first, rt.payloads[1]))
    if struct == "sensor":
        k = ("R_ts", "p_ts", "sign").index(field)
        s0: list[Any] = list(rt.sensors[0])
        s0[k] = value if field == "sign" else np.full(np.size(s0[k]), value)
        return dataclasses.replace(rt, sensors=(tuple(s0), rt.sensors[1]))
    if struct == "lifecycle":
        return dataclasses.replace(rt, lifecycle={**rt.lifecycle, field: value})
    safety = dict(rt.safety)
    old = safety[field]
    safety[field] = (np.full(np.size(old), value) if isinstance(old, np.ndarray)
                     else int(value) if field == "stale_cycles" else value)
    return dataclasses.replace(rt, safety=safety)


def _accepts(fn: Callable[[], object]) -> bool:
    try:
        fn()
    except NnvsicError:
        return False
    return True


def _toml_value(r: Range, v: float) -> str:
    if r.kind in ("flag", "int_order") and v in (0.0, 1.0):
        return "true" if v == 1.0 else "false"
    if r.kind == "int_order":
        return str(int(v))
    if r.kind == "int":
        return str(int(v))
    return repr(float(v))


def _set_toml(text: str, table: str, key: str, value: str) -> str:
    """``text`` with ``key = value`` in ``[table]`` (single-line values, as default.toml has).

    (modelgen.scene.toml_edit checks its edit by comparing the parsed result, which a NaN
    never equals.)
    """
    lines = text.splitlines()
    out, current, done = [], "", False
    for line in lines:
        m = re.match(r"^\[(\w+)\]\s*$", line)
        if m:
            current = m.group(1)
            out.append(line)
            if current == table:
                out.append(f"{key} = {value}")
                done = True
            continue
        if current == table and re.match(rf"^{re.escape(key)}\s*=", line):
            continue
        out.append(line)
    if not done:
        out += [f"[{table}]", f"{key} = {value}"]
    return "\n".join(out) + "\n"


def _config_accepts(text: str, r: Range, v: float) -> bool:
    table, key = r.config.split(".", 1)
    edited = _set_toml(text, table, key, _toml_value(r, v))
    assert tomllib.loads(edited)[table][key] is not None
    return _accepts(lambda: parse_config(edited, DEFAULT_CONFIG))


def _block_json(lay: Any, cycle: np.ndarray, name: str) -> tuple[str, str]:
    block = name.partition(":")[0]
    return block, json.dumps(cycle[lay.params.slice(block)].tolist())


def test_every_checker_gives_the_verdict_of_the_table(
        both: tuple[Controller, ReferenceController]) -> None:
    c, py = both
    lay = c.layout
    rt0 = runtime_params(c.cfg, c.arms)
    text = DEFAULT_CONFIG.read_text()
    scen = make_scenario("plastic", "circle", duration=0.05)
    probe = type(c.c_params)()
    check = c.model.lib.nnvsic_check_params
    check.argtypes = [ctypes.c_void_p]
    check.restype = ctypes.c_int
    n_checked = n_refused = 0
    for r in RANGES:
        upper = (np.concatenate([np.ravel(x) for x in _values(rt0, lay, r.upper)])
                 if r.kind in ("order", "int_order") else None)
        current = np.concatenate([np.ravel(x) for x in _values(rt0, lay, r.name)])
        verdicts = []
        for v in _candidates(r, current, upper):
            rt = _with(rt0, lay, r.name, v)
            want = check_params(lay, rt) == ""
            fill_params(probe, rt)
            got = {"python": want, "C nnvsic_check_params": check(ctypes.addressof(probe)) == 0}
            if is_cycle(r):
                def set_twin(rt: RuntimeParams = rt) -> None:
                    py.params = rt.cycle

                def set_c(rt: RuntimeParams = rt) -> None:
                    c.params = rt.cycle
                block, value = _block_json(lay, rt.cycle, r.name)

                def set_param(block: str = block, value: str = value) -> None:
                    configure_controller(py, scen, parse_params([f"{block}={value}"], None))
                # a block name reads as its TOML field (the others are named by the field
                # only); where the field sets other blocks too (vdic.M: vdic_tau = M/B) the
                # verdict is the field's, not the block's alone
                if block in DEPRECATED and PARAM_SOURCES[DEPRECATED[block]] == (block,):
                    got["--param"] = _accepts(set_param)
            else:
                def set_twin(rt: RuntimeParams = rt) -> None:
                    py.runtime = rt

                def set_c(rt: RuntimeParams = rt) -> None:
                    fill_params(c.c_params, rt)
                    c.apply_params()
            got["twin"] = _accepts(set_twin)
            got["C binding"] = _accepts(set_c)
            if r.config:
                got["TOML"] = _config_accepts(text, r, v)
            if r.name in ("force_f_d", "object_mass_estimate"):
                field = {"force_f_d": "f_d", "object_mass_estimate": "mass_estimate"}[r.name]

                def set_scenario(field: str = field, v: float = v) -> None:
                    configure_controller(py, apply_overrides(scen, {field: repr(v)}))
                got["--set"] = _accepts(set_scenario)
            assert len(set(got.values())) == 1, (r.name, v, got)
            verdicts.append(want)
            n_checked += 1
            n_refused += not want
            # back to the scene's values before the next candidate
            py.params = rt0.cycle
            py.runtime = rt0
            fill_params(c.c_params, rt0)
            c.apply_params()
        assert any(verdicts) and not all(verdicts), (r.name, verdicts)
    assert n_checked > 400 and n_refused > 200


def _values(rt: RuntimeParams, lay: Any, name: str) -> list[np.ndarray]:
    from modelgen.cycle_layout import range_values

    return range_values(lay, rt).block(name)


def test_the_table_covers_every_parameter(both: tuple[Controller, ReferenceController]) -> None:
    """Each block of the params vector and each field of the struct has an entry."""
    from modelgen.cycle_layout import FT_FIELDS, LIFECYCLE_FIELDS, SAFETY_FIELDS

    lay = both[0].layout
    names = {r.name.partition(":")[0] for r in RANGES}
    assert {f.name for f in lay.params.fields} <= names
    assert {f"safety.{n}" for n in SAFETY_FIELDS} <= names
    assert {f"ft.{n}" for n in FT_FIELDS} <= names  # the front-end: no check of its own
    assert {f"lifecycle.{n}" for n in LIFECYCLE_FIELDS} <= names
    assert {"x_o0", "vsic_K0", "sensor.R_ts", "sensor.p_ts", "sensor.sign",
            "sensor.payload_mass", "sensor.payload_com"} <= names
    assert BY_NAME["safety.stale_cycles"].hi == INT32_MAX
    # the theta0 parts tile the block
    sizes = {f.name: f.size for f in lay.params.fields}
    parts = [cycle_slice(f"nnvsic_theta0:{p}", lay.params.offsets, sizes) for p in "cbw"]
    assert parts[0].start == lay.params.offsets["nnvsic_theta0"]
    assert parts[0].stop == parts[1].start and parts[1].stop == parts[2].start
    assert parts[2].stop == parts[0].start + sizes["nnvsic_theta0"]


def test_param_flag_refuses_unsafe_values_in_one_line(capsys: pytest.CaptureFixture[str],
                                                      tmp_path: Any) -> None:
    """`--param dt=0` and `--param nn_B=-4600` (issue 9): exit 2, one line, nothing written."""
    from modelgen.cli import main

    # the blocks derived from a TOML field are named by it only (modelgen.param_names)
    for bad, why in (("dt=0", "must be >= 1e-05"), ("nn_B=-4600", "must be >= 0"),
                     ("nnvsic.B=-4600", "must be >= 0"), ("nn_theta0=[1, 2]", None),
                     ("vsic_sign=0.5", "set by vsic.law"),
                     ("vsic.law=sideways", "must be one of")):
        out = tmp_path / bad.split("=")[0]
        code = main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method",
                     "cic", "--duration", "0.05", "--no-plots", "--param", bad,
                     "--out", str(out)])
        err = capsys.readouterr().err
        assert code == 2, bad
        assert len(err.strip().splitlines()) == 1, err
        if why:
            assert why in err, err
        assert not out.exists()


def test_a_scene_whose_parameters_are_out_of_range_is_refused(
        tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    """A margin wider than half a joint range makes q_lo > q_hi.

    `generate` refuses the scene with one line (its defaults would fail nnvsic_init), and so
    does the twin.
    """
    from modelgen.cli import main
    from modelgen.robots import build_scene

    cfg_path = tmp_path / "wide.toml"
    cfg_path.write_text(_set_toml(DEFAULT_CONFIG.read_text(), "ik", "q_margin", "10.0"))
    out = tmp_path / "gen"
    assert main(["generate", "--config", str(cfg_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ik_q_lo1 must be <= ik_q_hi1" in err[0], err
    assert not out.exists()
    cfg = parse_config(cfg_path.read_text(), cfg_path)
    with pytest.raises(NnvsicError, match="ik_q_lo1 must be <= ik_q_hi1"):
        ReferenceController(cfg, build_scene(cfg))


@pytest.mark.parametrize("table, key, value", [
    ("arm1", "ft_sign", "0.5"),           # passed the schema, refused by C (issue 9)
    ("safety", "stale_cycles", "2147483648"),  # does not fit the C int32
    ("safety", "stale_cycles", "10000000000"),
    ("nnvsic", "B", "-4600.0"),
    ("scene", "dt", "0.0"),
    ("safety", "qd_max", "nan"),
    ("safety", "f_internal_max", "inf"),
])
def test_the_schema_refuses_what_c_refuses(table: str, key: str, value: str) -> None:
    """The values of issue 9 that the config let through now fail with one line."""
    from modelgen.errors import ConfigError

    text = _set_toml(DEFAULT_CONFIG.read_text(), table, key, value)
    with pytest.raises(ConfigError) as err:
        parse_config(text, DEFAULT_CONFIG)
    assert "\n" not in str(err.value) and key in str(err.value)


@pytest.mark.parametrize("field, value, table, key, toml", [
    ("cutoff_hz", 2e9, "ft", "cutoff_hz", "2e9"),
    ("tare_max", 2e9, "ft", "tare_max", "2e9"),
    ("payload_mass", 2e9, "arm1", "ft_payload_mass", "2e9"),
    ("payload_com", -2e9, "arm1", "ft_payload_com", "[0.0, -2e9, 0.0]"),
])
def test_the_front_end_takes_the_same_magnitude_bound(
        both: tuple[Controller, ReferenceController], field: str, value: float, table: str,
        key: str, toml: str) -> None:
    """The front-end's settings and payloads take the bound of every other parameter.

    They are entries of the range table: beyond MAX_MAGNITUDE the C library, the Python
    check, the twin and the TOML schema all refuse; at the bound C and Python accept.
    """
    from modelgen.param_ranges import MAX_MAGNITUDE

    for name in ("ft.cutoff_hz", "ft.tare_max", "sensor.payload_mass", "sensor.payload_com"):
        assert BY_NAME[name].hi == MAX_MAGNITUDE or BY_NAME[name].kind == "real"
    c, py = both
    lay = c.layout
    rt0 = runtime_params(c.cfg, c.arms)
    probe = type(c.c_params)()
    check = c.model.lib.nnvsic_check_params
    check.argtypes = [ctypes.c_void_p]
    check.restype = ctypes.c_int

    def with_value(v: float) -> RuntimeParams:
        if field in ("cutoff_hz", "tare_max"):
            return dataclasses.replace(rt0, ft={**rt0.ft, field: v})
        mass, com = rt0.payloads[0]
        first = (v, com) if field == "payload_mass" else (mass, np.array([0.0, v, 0.0]))
        return dataclasses.replace(rt0, payloads=(first, rt0.payloads[1]))

    for v, ok in ((value, False), (math.copysign(MAX_MAGNITUDE, value), True)):
        rt = with_value(v)
        fill_params(probe, rt)
        assert (check(ctypes.addressof(probe)) == 0) == ok, (field, v)
        assert (check_params(lay, rt) == "") == ok, (field, v)
    assert not _accepts(lambda: setattr(py, "runtime", with_value(value)))
    py.runtime = rt0
    edited = _set_toml(DEFAULT_CONFIG.read_text(), table, key, toml)
    assert not _accepts(lambda: parse_config(edited, DEFAULT_CONFIG))


def test_tare_at_reset_needs_a_window_everywhere(
        both: tuple[Controller, ReferenceController]) -> None:
    """``ft.tare_at_reset = 1`` with ``tare_cycles = 0`` is refused everywhere in one line.

    An ``int_order`` entry: C, the Python check and the twin refuse it; 0 cycles without it
    pass.
    """
    c, py = both
    rt0 = runtime_params(c.cfg, c.arms)
    probe = type(c.c_params)()
    check = c.model.lib.nnvsic_check_params
    check.argtypes = [ctypes.c_void_p]
    check.restype = ctypes.c_int
    for at_reset, ok in ((1, False), (0, True)):
        rt = dataclasses.replace(rt0, ft={**rt0.ft, "tare_cycles": 0, "tare_at_reset": at_reset})
        fill_params(probe, rt)
        assert (check(ctypes.addressof(probe)) == 0) == ok
        msg = check_params(c.layout, rt)
        assert (msg == "") == ok
        if not ok:
            assert msg == ("parameter ft.tare_at_reset must be <= ft.tare_cycles (1 (tare at "
                           "reset) needs tare_cycles >= 1), got 1.0")
            with pytest.raises(NnvsicError, match="ft.tare_at_reset must be <= ft.tare_cycles"):
                py.runtime = rt
    py.runtime = rt0
