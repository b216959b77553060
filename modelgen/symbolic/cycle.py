"""One control cycle of the two-level controller as a CasADi SX function per method.

Follows ``docs/cycle.md`` section by section (the reference implementation follows the same
text independently). Every gain is read from the ``params`` input, so that tuning needs no
regeneration; the structure (arm models, WNN size, wavelet, grasp weighting) is fixed at
generation time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from modelgen.config import SceneConfig
from modelgen.cycle_layout import METHODS, N_INPUTS, CycleLayout, Layout, layout_of
from modelgen.robots import ArmModel
from modelgen.symbolic.grasp import grasp_exprs
from modelgen.symbolic.kinematics import tool_kinematics
from modelgen.symbolic.wnn import wnn_expr

SIDES = (1.0, -1.0)
"""sigma_i: the inward grasp normal of arm i is sigma_i * y_O."""


class _Blocks:
    """Named access to the blocks of a flat SX vector laid out by a :class:`Layout`."""

    def __init__(self, layout: Layout, vec: ca.SX) -> None:
        self.layout = layout
        self.vec = vec

    def __getitem__(self, name: str) -> ca.SX:
        return self.vec[self.layout.slice(name)]

    def mat3(self, name: str) -> ca.SX:
        """A 9-entry block as a 3 x 3 matrix (column-major)."""
        return ca.reshape(self[name], 3, 3)


def rpy_matrix(rpy: ca.SX) -> ca.SX:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of the roll-pitch-yaw angles ``rpy`` (3), 3 x 3."""
    cr, sr = ca.cos(rpy[0]), ca.sin(rpy[0])
    cp, sp = ca.cos(rpy[1]), ca.sin(rpy[1])
    cy, sy = ca.cos(rpy[2]), ca.sin(rpy[2])
    return ca.vertcat(
        ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        ca.horzcat(-sp, cp * sr, cp * cr),
    )


def _clip(x: ca.SX, lo: ca.SX | float, hi: ca.SX | float) -> ca.SX:
    return ca.fmin(ca.fmax(x, lo), hi)


def _deadband(x: ca.SX, d: ca.SX) -> ca.SX:
    return x - _clip(x, -d, d)


def _vee(s: ca.SX) -> ca.SX:
    return ca.vertcat(s[2, 1], s[0, 2], s[1, 0])


def spd_solve(a: ca.SX, b: ca.SX) -> ca.SX:
    """Solve A X = B for a symmetric positive definite A (n x n) by an unrolled LDL^T.

    Cheaper in generated code than ``casadi.solve`` (no pivoting, no square roots); A is
    J J^T + lambda^2 I here, positive definite by construction.
    """
    n = a.shape[0]
    low = [[ca.SX(0.0)] * n for _ in range(n)]
    d = [ca.SX(0.0)] * n
    for j in range(n):
        acc = a[j, j]
        for k in range(j):
            acc = acc - low[j][k] * low[j][k] * d[k]
        d[j] = acc
        for i in range(j + 1, n):
            acc = a[i, j]
            for k in range(j):
                acc = acc - low[i][k] * low[j][k] * d[k]
            low[i][j] = acc / d[j]
    cols = []
    for c in range(b.shape[1]):
        y = [ca.SX(0.0)] * n
        for i in range(n):
            acc = b[i, c]
            for k in range(i):
                acc = acc - low[i][k] * y[k]
            y[i] = acc
        x = [ca.SX(0.0)] * n
        for i in reversed(range(n)):
            acc = y[i] / d[i]
            for k in range(i + 1, n):
                acc = acc - low[k][i] * x[k]
            x[i] = acc
        cols.append(ca.vertcat(*x))
    return ca.horzcat(*cols)


@dataclass
class _SqueezeLaw:
    """Result of a method's law on the squeeze axis of one arm."""

    edd: ca.SX
    report_k: ca.SX
    f_hat: ca.SX
    updates: dict[str, ca.SX]
    """State blocks (of this arm) that the law updates, with their next values."""


SqueezeBuilder = Callable[[int, ca.SX, ca.SX, ca.SX, ca.SX, _Blocks, _Blocks, SceneConfig],
                          _SqueezeLaw]


def _law_cic(i: int, e: ca.SX, de: ca.SX, df: ca.SX, hold: ca.SX, s: _Blocks, p: _Blocks,
             cfg: SceneConfig) -> _SqueezeLaw:
    edd = (df - p["cic_B"] * de - p["cic_K"] * e) / p["cic_M"]
    return _SqueezeLaw(edd=edd, report_k=p["cic_K"], f_hat=ca.SX(0.0), updates={})


def _law_vdic(i: int, e: ca.SX, de: ca.SX, df: ca.SX, hold: ca.SX, s: _Blocks, p: _Blocks,
              cfg: SceneConfig) -> _SqueezeLaw:
    phi = s[f"phi{i}"]
    edd = (df - p["vdic_B"] * de + p["vdic_B"] * phi) / p["vdic_M"]
    rate = (p["dt"] / p["t_ref"]) * p["vdic_sigma"] * df / p["vdic_B"]
    phi_next = _clip(phi + (1 - hold) * rate, -p["vdic_phi_max"], p["vdic_phi_max"])
    return _SqueezeLaw(edd=edd, report_k=ca.SX(0.0), f_hat=ca.SX(0.0),
                       updates={f"phi{i}": phi_next})


def _law_vsic(i: int, e: ca.SX, de: ca.SX, df: ca.SX, hold: ca.SX, s: _Blocks, p: _Blocks,
              cfg: SceneConfig) -> _SqueezeLaw:
    k = s[f"k{i}"]
    edd = (df - p["vsic_B"] * de - k * e) / p["vsic_M"]
    rate = (p["dt"] / p["t_ref"]) * p["vsic_sign"] * p["vsic_lam"] * df
    k_next = _clip(k + (1 - hold) * rate, 0.0, p["vsic_K_max"])
    return _SqueezeLaw(edd=edd, report_k=k, f_hat=ca.SX(0.0), updates={f"k{i}": k_next})


def _law_nnvsic(i: int, e: ca.SX, de: ca.SX, df: ca.SX, hold: ca.SX, s: _Blocks, p: _Blocks,
                cfg: SceneConfig) -> _SqueezeLaw:
    n = cfg.nnvsic.n_nodes
    theta = s[f"theta{i}"]
    x_in = ca.vertcat(e / p["nn_e_scale"], df / p["nn_f_scale"])
    f_hat = wnn_expr(x_in, theta, n, N_INPUTS, cfg.nnvsic.wavelet)
    gamma = ca.gradient(f_hat, theta)
    edd = (df - p["nn_B"] * de - f_hat) / p["nn_M"]
    g = p["nn_inv_mass"] / p["nn_M"] + (1 - p["nn_inv_mass"])
    # theta_dot = g Gamma de - beta1 (theta - leak0 theta0) + sign beta2 Gamma df, with the
    # scalar factors gathered first so that each of the n(2N+1) entries costs few operations
    grad_coef = g * de + p["nn_sign"] * p["nn_beta2"] * df
    leak_target = p["nn_leak0"] * p["nn_theta0"]
    theta_dot = grad_coef * gamma - p["nn_beta1"] * (theta - leak_target)
    m = n * N_INPUTS
    step = (1 - hold) * p["dt"]
    rates = ca.vertcat(ca.repmat(step * p["nn_rate_c"], m, 1),
                       ca.repmat(step * p["nn_rate_b"], m, 1),
                       ca.repmat(step * p["nn_rate_w"], n, 1))
    raw = theta + rates * theta_dot
    projected = ca.vertcat(_clip(raw[:m], -p["nn_c_max"], p["nn_c_max"]),
                           ca.fmax(raw[m:2 * m], p["nn_b_min"]),
                           _clip(raw[2 * m:], -p["nn_w_max"], p["nn_w_max"]))
    theta_next = ca.if_else(p["nn_project"] != 0, projected, raw)
    report_k = f_hat * e / (e * e + p["nn_k_eps"] * p["nn_k_eps"])
    return _SqueezeLaw(edd=edd, report_k=report_k, f_hat=f_hat,
                       updates={f"theta{i}": theta_next})


SQUEEZE_LAWS: dict[str, SqueezeBuilder] = {
    "cic": _law_cic, "vdic": _law_vdic, "vsic": _law_vsic, "nnvsic": _law_nnvsic,
}
GATE_PARAM = {"cic": None, "vdic": "vdic_gate", "vsic": "vsic_gate", "nnvsic": "nn_gate"}
MB_PARAMS = {"cic": ("cic_M", "cic_B"), "vdic": ("vdic_M", "vdic_B"),
             "vsic": ("vsic_M", "vsic_B"), "nnvsic": ("nn_M", "nn_B")}


def _gram(jac: ca.SX, damping2: ca.SX) -> ca.SX:
    """J J^T + damping2 I, each of the 21 distinct entries built once (it is symmetric)."""
    rows = jac.shape[0]
    entries: dict[tuple[int, int], ca.SX] = {}
    for i in range(rows):
        for j in range(i, rows):
            acc = ca.dot(jac[i, :].T, jac[j, :].T)
            entries[(i, j)] = acc + damping2 if i == j else acc
    return ca.vertcat(*[ca.horzcat(*[entries[(min(i, j), max(i, j))] for j in range(rows)])
                        for i in range(rows)])


def _ik_step(q: ca.SX, p_t: ca.SX, r_t: ca.SX, jac: ca.SX, p_cmd: ca.SX, r_cmd: ca.SX,
             q_rest: ca.SX, q_lo: ca.SX, q_hi: ca.SX, p: _Blocks) -> ca.SX:
    """One damped least-squares step towards (p_cmd, r_cmd) with a null-space posture pull."""
    err = ca.vertcat(p_cmd - p_t, 0.5 * _vee(r_cmd @ r_t.T - r_t @ r_cmd.T))
    a = _gram(jac, p["ik_damping"] * p["ik_damping"])
    v = q_rest - q
    sol = spd_solve(a, ca.horzcat(err, jac @ v))
    dq = p["ik_gain"] * (jac.T @ sol[:, 0]) + p["ik_k_null"] * (v - jac.T @ sol[:, 1])
    return _clip(q + dq, q_lo, q_hi)


def cycle_exprs(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel], method: str,
                inputs: dict[str, ca.SX]) -> dict[str, ca.SX]:
    """SX expressions of the outputs of one cycle (docs/cycle.md), from SX ``inputs``.

    ``inputs`` holds q1, q2, F1, F2, xod, dxod, ddxod, state, params; the result holds
    q_cmd1, q_cmd2, state_next, diag.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got '{method}'")
    lay: CycleLayout = layout_of(cfg, arms)
    s = _Blocks(lay.state, inputs["state"])
    p = _Blocks(lay.params, inputs["params"])
    qs = (inputs["q1"], inputs["q2"])
    forces = (inputs["F1"], inputs["F2"])
    xod, dxod, ddxod = inputs["xod"], inputs["dxod"], inputs["ddxod"]

    # 1. kinematics
    kin = [tool_kinematics(arm, q) for arm, q in zip(arms, qs, strict=True)]
    p_t = (kin[0][0], kin[1][0])

    # 2. force decomposition and external wrench
    p_o_est = 0.5 * (p_t[0] + p_t[1])
    split = grasp_exprs(p_t[0] - p_o_est, p_t[1] - p_o_est, forces[0], forces[1],
                        cfg.split.weighting)
    f_g = ca.vertcat(0, 0, -p["mass"] * p["gravity"], 0, 0, 0)
    accel = ca.vertcat(ddxod[0:3], ca.SX.zeros(3, 1))
    f_e0 = -split["Fnet"] - f_g + p["fe_accel"] * p["mass"] * accel
    f_e = ca.vertcat(_deadband(f_e0[0:3], p["fe_db_force"]),
                     _deadband(f_e0[3:6], p["fe_db_torque"]))

    # 3. object-level HIC
    x_om, dx_om = s["x_om"], s["dx_om"]
    mu_x, mu_f = p["mu_x"], p["mu_f"]
    xdd_om = mu_x * ddxod + (f_e - mu_f * p["f_ed"] + p["hic_B"] * (mu_x * dxod - dx_om)
                             + mu_x * p["hic_K"] * (xod - x_om)) / p["hic_M"]
    dx_next = dx_om + p["dt"] * xdd_om
    x_next = x_om + p["dt"] * dx_next

    # 4. tool references
    r_o = rpy_matrix(x_next[3:6])
    p_o = x_next[0:3]

    updates: dict[str, ca.SX] = {"x_om": x_next, "dx_om": dx_next}
    diag: dict[str, ca.SX] = {"f_e": f_e, "fI": split["fI"], "fM": split["fM"],
                              "Fnet": split["Fnet"], "x_om": x_next}
    q_cmd = []
    f_track = ca.SX(0.0)
    m_name, b_name = MB_PARAMS[method]
    gate_name = GATE_PARAM[method]
    for idx in range(2):
        i = idx + 1
        sign = SIDES[idx]
        flip = ca.diag(ca.vertcat(1.0, sign, 1.0))
        p_id = p_o + r_o @ p[f"r{i}"]
        r_id = r_o @ p.mat3(f"rot{i}")

        # 5. errors in signed object axes
        f_int = split["fI"][6 * idx: 6 * idx + 3]
        f_tilde = flip @ (r_o.T @ f_int)
        df = ca.vertcat(0.0, p["f_d"], 0.0) - f_tilde
        f_track = f_track + 0.5 * f_tilde[1]
        normal = r_o @ ca.vertcat(0.0, sign, 0.0)
        contact = ca.dot(normal, forces[idx][0:3]) > p["f_contact"]
        hold = ca.SX(0.0) if gate_name is None else p[gate_name] * (1 - contact)

        # 6. manipulator-level laws
        e, de = s[f"e{i}"], s[f"de{i}"]
        k_t = p["tan_K"]
        edd_t = (df - p[b_name] * de - k_t * e) / p[m_name]
        law = SQUEEZE_LAWS[method](i, e[1], de[1], df[1], hold, s, p, cfg)
        edd = ca.vertcat(edd_t[0], law.edd, edd_t[2])
        de_free = de + p["dt"] * edd
        e_raw = e + p["dt"] * de_free
        e_next = _clip(e_raw, -p["e_max"], p["e_max"])
        de_next = ca.if_else(ca.fabs(e_raw) > p["e_max"], 0.0, de_free)
        updates.update({f"e{i}": e_next, f"de{i}": de_next, **law.updates})

        # 7. commanded pose, 8. joint command
        p_cmd = p_id + r_o @ (flip @ e_next)
        p_ti, r_ti, jac = kin[idx]
        q_cmd.append(_ik_step(qs[idx], p_ti, r_ti, jac, p_cmd, r_id, p[f"q_rest{i}"],
                              p[f"q_lo{i}"], p[f"q_hi{i}"], p))
        diag.update({f"K{i}": law.report_k, f"Fhat{i}": law.f_hat, f"e{i}": e_next,
                     f"df{i}": df, f"contact{i}": contact, f"p_T{i}": p_ti,
                     f"p_cmd{i}": p_cmd})
    diag["f_I"] = f_track

    state_next = ca.vertcat(*[updates.get(f.name, s[f.name]) for f in lay.state.fields])
    diag_vec = ca.vertcat(*[diag[f.name] for f in lay.diag.fields])
    return {"q_cmd1": q_cmd[0], "q_cmd2": q_cmd[1], "state_next": state_next,
            "diag": diag_vec}


INPUT_NAMES = ("q1", "q2", "F1", "F2", "xod", "dxod", "ddxod", "state", "params")
OUTPUT_NAMES = ("q_cmd1", "q_cmd2", "state_next", "diag")


def build_cycle_function(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
                         method: str) -> ca.Function:
    """CasADi Function ``nnvsic_cycle_<method>`` of one control cycle, outputs dense."""
    lay = layout_of(cfg, arms)
    sizes = {"q1": arms[0].n, "q2": arms[1].n, "F1": 6, "F2": 6, "xod": 6, "dxod": 6,
             "ddxod": 6, "state": lay.state.size, "params": lay.params.size}
    inputs = {name: ca.SX.sym(name, sizes[name]) for name in INPUT_NAMES}
    out = cycle_exprs(cfg, arms, method, inputs)
    return ca.Function(f"nnvsic_cycle_{method}", [inputs[n] for n in INPUT_NAMES],
                       [ca.densify(out[n]) for n in OUTPUT_NAMES], list(INPUT_NAMES),
                       list(OUTPUT_NAMES))


def build_ik_function(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
                      arm_index: int) -> ca.Function:
    """CasADi Function ``nnvsic_ik_arm<i>(q, p_cmd[3], R_cmd[9], params) -> q_cmd``.

    The joint-command step of docs/cycle.md §8 alone (the runtime's retreat uses it):
    ``R_cmd`` is column-major, the gains and limits come from ``params``.
    """
    lay = layout_of(cfg, arms)
    arm = arms[arm_index - 1]
    q = ca.SX.sym("q", arm.n)
    p_cmd = ca.SX.sym("p_cmd", 3)
    r_cmd = ca.SX.sym("R_cmd", 9)
    params = ca.SX.sym("params", lay.params.size)
    p = _Blocks(lay.params, params)
    p_t, r_t, jac = tool_kinematics(arm, q)
    q_cmd = _ik_step(q, p_t, r_t, jac, p_cmd, ca.reshape(r_cmd, 3, 3), p[f"q_rest{arm_index}"],
                     p[f"q_lo{arm_index}"], p[f"q_hi{arm_index}"], p)
    return ca.Function(f"nnvsic_ik_arm{arm_index}", [q, p_cmd, r_cmd, params],
                       [ca.densify(q_cmd)], ["q", "p_cmd", "R_cmd", "params"], ["q_cmd"])
