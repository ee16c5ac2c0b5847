"""Symbolic derivation of the 3-D equations of motion (sympy) and the code generator of
:mod:`gyro_env.physics._eom3d`, the compiled functions :mod:`gyro_env.physics.model3d` integrates.

Re-run after changing the model (needs sympy, in the ``dev`` extra)::

    python -m gyro_env.physics.derive3d            # writes gyro_env/physics/_eom3d.py

Model (the 2-D model of :mod:`gyro_env.physics.dynamics` extended to three dimensions; ``docs/model.md``, Three dimensions):

* Generalized coordinates ``q = (x, y, z, theta, chi, psi, phi_1 [, phi_2])``: the
  reference point (centre of the horizontal mass), the pile's attitude
  ``R = R_y(-theta) R_x(chi) R_z(psi)`` -- ``theta`` the in-plane tilt of the 2-D model
  (positive tilts the top towards -x), ``chi`` the cross-plane tilt (positive tilts the top
  towards -y), ``psi`` the yaw about the pile's own axis -- and the gimbal angles
  (equilibrium ``pi/2``). The pile's axis is ``a = R e_z = (-sin th cos chi, -sin chi,
  cos th cos chi)``.
* Kinetic energy, with ``w = R^T omega`` the pile's body angular velocity::

      T = 1/2 m_x (xdot^2 + ydot^2) + 1/2 m_z zdot^2 + 1/2 I (w_x^2 + w_y^2) + 1/2 I_a w_z^2
          + sum_k [ 1/2 I_xy,k (|w + phidot_k g_k|^2 - (w . s_k)^2)
                    + 1/2 I_z,k (spin_k + w . s_k)^2 ]

  ``I`` the pile's transverse inertia about the reference point (steel, trapped and added
  water, the CMGs as point masses at the top: the 2-D ``I``), ``I_a`` its axial inertia
  (steel only: the water inside does not turn with it), ring ``k`` gimballed about the body
  axis ``g_k`` with its spin axis ``s_k = sin(phi_k) s0_k + cos(phi_k) (s0_k x g_k)``
  (``s0_k`` at ``phi_k = pi/2``) spinning at the constant ``spin_k`` relative to its gimbal
  (held by its motor; ``H_k = I_z,k spin_k``). No small angles anywhere.
* Potential: ``V = m_z g (z + e a_z) + 1/2 k_w max(|h| - L0, 0)^2 + 1/2 k_g |G|^2
  + 1/2 k_psi psi^2 + V_buoy`` with the hook ``h = r + L_cg a`` (crane tip at the origin), the
  gripper contact ``G`` (horizontal offset of the pile axis at the gripper's height
  ``-D_g``: ``G = (x, y) + t (a_x, a_y)``, ``t = (-D_g - z) / a_z``), the yaw restraint of
  the gripper's rollers ``k_psi`` and ``V_buoy = rho g A_steel d^2 / (2 a_z)``, ``d`` the depth
  of the pile bottom (``d = -C - z + A a_z``).

The equations ``M(q) qddot = f(q, qdot) + Q`` come from Lagrange's equations,
``M = d2T/dqdot2``, ``f = dT/dq - (d2T/dqdot dq) qdot - dV/dq``; the tension-only wire and
the buoyancy enter through their gradients with ``max(., 0)`` evaluated in the generated
code. ``T2`` (the quadratic part of ``T``) plus ``V`` is the conserved energy without
loads, damping and torque (the spin's linear terms do no work).
"""

from __future__ import annotations

import sys
from pathlib import Path

#: parameter vector layout of the generated functions (one entry per name)
PARAMS = ("mx", "mz", "I", "Ia", "Lcg", "L0", "kw", "kg", "Dg", "grav", "kb", "C", "A", "e",
          "kpsi")
CMG_PARAMS = ("Ixy", "Iz", "H", "gx", "gy", "gz", "sx", "sy", "sz")
DOF = ("x", "y", "z", "theta", "chi", "psi")


def derive(n_cmg: int):
    """The symbolic model with ``n_cmg`` rings: ``(q, qd, params, M, f, T2, V_smooth, Lw,
    grad_Lw, d, grad_d, az, grad_az)`` (sympy objects)."""
    import sympy as sp
    q = sp.symbols(" ".join(DOF + tuple(f"phi{k}" for k in range(n_cmg))), real=True)
    qd = sp.symbols(" ".join(f"{n}_d" for n in DOF + tuple(f"phi{k}" for k in range(n_cmg))),
                    real=True)
    p = {n: sp.Symbol(n, real=True) for n in PARAMS}
    cp = [{n: sp.Symbol(f"{n}{k}", real=True) for n in CMG_PARAMS} for k in range(n_cmg)]
    x, y, z, th, ch, ps = q[:6]

    def rx(a):
        return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])

    def ry(a):
        return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])

    def rz(a):
        return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])

    R = ry(-th) * rx(ch) * rz(ps)
    a = R * sp.Matrix([0, 0, 1])
    a = sp.Matrix([sp.simplify(c) for c in a])
    # body angular velocity from the attitude's time derivative: skew(w) = R^T Rdot
    t = sp.Symbol("t")
    subs_t = {qq: sp.Function(f"_{qq.name}")(t) for qq in (th, ch, ps)}
    Rt = R.subs(subs_t)
    W = (Rt.T * Rt.diff(t))
    back = {sp.Derivative(subs_t[qq], t): qdd for qq, qdd in zip((th, ch, ps), qd[3:6])}
    back.update({v: k for k, v in subs_t.items()})
    W = W.subs(back)
    w = sp.Matrix([sp.simplify(W[2, 1]), sp.simplify(W[0, 2]), sp.simplify(W[1, 0])])

    T = (p["mx"] * (qd[0] ** 2 + qd[1] ** 2) + p["mz"] * qd[2] ** 2
         + p["I"] * (w[0] ** 2 + w[1] ** 2) + p["Ia"] * w[2] ** 2) / 2
    T2 = T
    for k in range(n_cmg):
        c = cp[k]
        g = sp.Matrix([c["gx"], c["gy"], c["gz"]])
        s0 = sp.Matrix([c["sx"], c["sy"], c["sz"]])
        phi = q[6 + k]
        s = sp.sin(phi) * s0 + sp.cos(phi) * s0.cross(g)
        wr = w + qd[6 + k] * g
        ws = (w.T * s)[0]
        quad = (c["Ixy"] * ((wr.T * wr)[0] - ws ** 2) + c["Iz"] * ws ** 2) / 2
        T += quad + c["H"] * ws            # 1/2 Iz (spin + w.s)^2 less its constant part
        T2 += quad
    # potential: the smooth part by differentiation; wire and buoyancy through gradients
    r = sp.Matrix([x, y, z])
    hook = r + p["Lcg"] * a
    Lw = sp.sqrt((hook.T * hook)[0])
    tg = (-p["Dg"] - z) / a[2]
    gx_, gy_ = x + tg * a[0], y + tg * a[1]
    V = p["mz"] * p["grav"] * (z + p["e"] * a[2]) + p["kg"] * (gx_ ** 2 + gy_ ** 2) / 2 \
        + p["kpsi"] * ps ** 2 / 2
    d = -p["C"] - z + p["A"] * a[2]
    n = len(q)
    grad = lambda e: [sp.diff(e, qq) for qq in q]       # noqa: E731
    M = sp.Matrix(n, n, lambda i, j: sp.diff(T, qd[i], qd[j]))
    dTdq = grad(T)
    pq = [sp.diff(T, qd[i]) for i in range(n)]
    f = [dTdq[i] - sum(sp.diff(pq[i], q[j]) * qd[j] for j in range(n)) - sp.diff(V, q[i])
         for i in range(n)]
    # the linearization about a rest state (qdot = 0) with the wire taut and the bottom
    # under water: M qddot + G qdot + K q = 0, G the gyroscopic (skew) matrix of the spin's
    # linear terms, K the Hessian of the whole potential
    V_all = V + p["kw"] * (Lw - p["L0"]) ** 2 / 2 + p["kb"] * d ** 2 / (2 * a[2])
    rest = {v: 0 for v in qd}
    K = sp.Matrix(n, n, lambda i, j: sp.diff(V_all, q[i], q[j]))
    G = sp.Matrix(n, n, lambda i, j: (sp.diff(pq[i], q[j]) - sp.diff(pq[j], q[i])).subs(rest))
    return dict(q=q, qd=qd, p=p, cp=cp, M=M, f=f, T2=T2, V=V, Lw=Lw, grad_Lw=grad(Lw), d=d,
                grad_d=grad(d), az=a[2], grad_az=grad(a[2]), axis=a, w=w, K=K, G=G)


def _unpack(model, n_cmg) -> list[str]:
    lines = []
    for i, qq in enumerate(model["q"]):
        lines.append(f"    {qq.name} = q[{i}]")
    for i, qq in enumerate(model["qd"]):
        lines.append(f"    {qq.name} = qd[{i}]")
    for i, n in enumerate(PARAMS):
        lines.append(f"    {n} = p[{i}]")
    for k in range(n_cmg):
        for j, n in enumerate(CMG_PARAMS):
            lines.append(f"    {n}{k} = p[{len(PARAMS) + k * len(CMG_PARAMS) + j}]")
    return lines


def _emit(name: str, args: str, model, n_cmg: int, outputs: list[tuple[str, object]],
          doc: str, ret: str | None = None, extra: list[str] | None = None) -> str:
    """A numba function computing ``outputs`` ((target, expression) pairs) with common
    subexpressions eliminated."""
    import sympy as sp
    from sympy.printing.pycode import PythonCodePrinter
    pr = PythonCodePrinter({"fully_qualified_modules": True, "standard": "python3"})
    exprs = [e for _, e in outputs]
    reps, red = sp.cse(exprs, symbols=sp.numbered_symbols("c"), optimizations="basic")
    lines = ["@njit(cache=True)", f"def {name}({args}):", f'    """{doc}"""']
    used = set().union(*[e.free_symbols for e in red], *[e.free_symbols for _, e in reps])
    for ln in _unpack(model, n_cmg):
        var = ln.split("=")[0].strip()
        if any(s.name == var for s in used):
            lines.append(ln)
    lines += extra or []
    for sym, e in reps:
        lines.append(f"    {sym} = {pr.doprint(e)}")
    for (target, _), e in zip(outputs, red):
        lines.append(f"    {target} = {pr.doprint(e)}")
    if ret:
        lines.append(f"    return {ret}")
    return "\n".join(lines) + "\n"


def generate(n_cmgs=(1, 2)) -> str:
    out = ["\n".join(['"""Generated by ``python -m gyro_env.physics.derive3d`` from the symbolic model '
                      'in', ':mod:`gyro_env.physics.derive3d`. Do not edit: re-run the derivation."""',
                      "# ruff: noqa", "import math", "", "from gyro_env._util.jit import njit", "",
                      f"PARAMS = {PARAMS!r}", f"CMG_PARAMS = {CMG_PARAMS!r}"])]
    for n in n_cmgs:
        m = derive(n)
        nq = len(m["q"])
        body = _emit(f"mass_f_{n}", "q, qd, p, M, f", m, n,
                     [(f"M[{i}, {j}]", m["M"][i, j]) for i in range(nq) for j in range(i, nq)]
                     + [(f"f[{i}]", m["f"][i]) for i in range(nq)],
                     f"Mass matrix ``M`` ({nq}x{nq}, upper triangle then mirrored) and "
                     f"forcing ``f`` (smooth potential only) with {n} CMG(s).")
        mirror = "".join(f"    M[{j}, {i}] = M[{i}, {j}]\n" for i in range(nq)
                         for j in range(i + 1, nq))
        out.append(body + mirror)
        out.append(_emit(f"geometry_{n}", "q, p, g_lw, g_d, g_az", m, n,
                         [("lw", m["Lw"]), ("d", m["d"]), ("az", m["az"])]
                         + [(f"g_lw[{i}]", e) for i, e in enumerate(m["grad_Lw"])]
                         + [(f"g_d[{i}]", e) for i, e in enumerate(m["grad_d"])]
                         + [(f"g_az[{i}]", e) for i, e in enumerate(m["grad_az"])],
                         "Wire length, pile-bottom depth, axis z-component and their "
                         "gradients (for the tension-only wire and the buoyancy).",
                         ret="lw, d, az"))
        out.append(_emit(f"energy_{n}", "q, qd, p", m, n,
                         [("t2", m["T2"]), ("v", m["V"])],
                         "Quadratic kinetic energy ``T2`` and the smooth potential (J).",
                         ret="t2, v"))
        out.append(_emit(f"linear_{n}", "q, p, K, G", m, n,
                         [(f"K[{i}, {j}]", m["K"][i, j]) for i in range(nq) for j in range(nq)]
                         + [(f"G[{i}, {j}]", m["G"][i, j]) for i in range(nq)
                            for j in range(nq)],
                         "Stiffness ``K`` (the potential's Hessian, wire taut, bottom wet) "
                         "and gyroscopic matrix ``G`` at a rest state ``q``: the "
                         "linearization ``M qddot + G qdot + K q = 0``."))
        out.append(_emit(f"body_rates_{n}", "q, qd, p, w", m, n,
                         [(f"w[{i}]", e) for i, e in enumerate(m["w"])],
                         "The pile's body angular velocity (rad/s)."))
    return "\n\n".join(out)


def main(argv=None) -> int:
    target = Path(__file__).with_name("_eom3d.py")
    target.write_text(generate())
    print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
