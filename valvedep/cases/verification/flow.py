"""Verifications of the flow solver: exact channel flows, a manufactured Navier–Stokes
solution, the DFG 2D-1 cylinder benchmark and the lubrication leakage of a plain land.

Each ``verify_*`` function returns a :class:`valvedep.report.Report` (table + JSON data);
the ``*_study`` functions return plain numbers and are what the tests call.
"""

from __future__ import annotations

import math
import time

import numpy as np
from skfem import Functional, asm

from ...flow.fuel import Fluid, fuel
from ...flow.taylor_hood import BoundaryData, TaylorHoodSpace, solve_steady
from ...geometry.meshing import graded_points, skfem_mesh, tensor_union_mesh
from ...report import Report

# ---------------------------------------------------------------------------------------
# exact channel flows


def _channel(length: float, height: float, nx: int, ny: int, skew: float = 0.0):
    """A plane channel ``[0, length] × [0, height]`` meshed with ``nx × ny`` quads split in
    two; interior vertices shifted axially by ``skew`` × cell size (an unstructured-like,
    non-aligned mesh on which P2 must still be exact)."""
    xs = np.linspace(0.0, length, nx + 1)
    ys = np.linspace(0.0, height, ny + 1)
    points, tris = tensor_union_mesh(xs, ys, lambda x, y: np.ones_like(x, dtype=bool))
    if skew:
        inner = (points[:, 0] > 0) & (points[:, 0] < length)
        points = points.copy()
        dx = length / nx
        points[inner, 0] += skew * dx * np.sin(7.0 * points[inner, 1] / height
                                                + 3.0 * points[inner, 0] / length)
    mesh = skfem_mesh(points, tris)
    eps = 1e-9 * max(length, height)
    return mesh.with_boundaries({
        "inlet": lambda x: np.abs(x[0]) < eps,
        "outlet": lambda x: np.abs(x[0] - length) < eps,
        "bottom": lambda x: np.abs(x[1]) < eps,
        "top": lambda x: np.abs(x[1] - height) < eps})


def couette_poiseuille_exact(y, h, G, mu, U_bottom):
    """u_x(y) = U_b (1 − y/h) + G/(2μ) y (h − y): bottom wall moving at ``U_bottom``, top
    wall fixed, axial pressure gradient −G (m/s)."""
    return U_bottom * (1.0 - y / h) + G / (2.0 * mu) * y * (h - y)


def channel_study(U_bottom: float = 0.0, navier_stokes: bool = True, nx: int = 12,
                  ny: int = 8, linear_solver: str = "auto") -> dict:
    """Pressure-driven (and, with ``U_bottom``, wall-driven) plane channel against the exact
    parallel-flow solution. Navier–Stokes: convection vanishes identically for parallel
    flow, so the exact solution is the same.

    Returns max_rel_error (max nodal |u_h − u| / max|u|), flow_rate_rel_error, p_rel_error.
    """
    L, h, mu, rho, dp = 3.0, 1.0, 0.7, 1.3, 2.4
    G = dp / L
    mesh = _channel(L, h, nx, ny, skew=0.3)
    space = TaylorHoodSpace(mesh)
    b = mesh.boundaries
    bc = BoundaryData(dirichlet=[(b["bottom"], (U_bottom, 0.0)), (b["top"], (0.0, 0.0))],
                      pressure=[(b["inlet"], dp), (b["outlet"], 0.0)],
                      backflow=[b["outlet"]])
    u, p, _, rep = solve_steady(space, bc, mu=mu, rho=rho, navier_stokes=navier_stokes,
                                linear_solver=linear_solver)
    X = space.basis_u.doflocs
    ex = np.where(space.component == 0, couette_poiseuille_exact(X[1], h, G, mu, U_bottom), 0.0)
    err = np.abs(u - ex).max() / np.abs(ex).max()
    q_exact = U_bottom * h / 2.0 + G * h ** 3 / (12.0 * mu)
    q = space.flux(u, b["outlet"])
    px = space.basis_p.doflocs[0]
    p_err = np.abs(p - dp * (1 - px / L)).max() / dp
    return {"max_rel_error": float(err), "flow_rate_rel_error": float(abs(q / q_exact - 1)),
            "pressure_rel_error": float(p_err), "dofs": rep.n_dofs,
            "iterations": rep.iterations, "residual": rep.residuals[-1]}


def verify_poiseuille(**_) -> Report:
    """Plane Poiseuille flow: P2/P1 reproduces the parabola and the linear pressure exactly."""
    r = channel_study(U_bottom=0.0)
    rows = [["max |u_h - u| / max u", r["max_rel_error"], 1e-10],
            ["|Q_h / Q - 1|", r["flow_rate_rel_error"], 1e-10],
            ["max |p_h - p| / dp", r["pressure_rel_error"], 1e-10]]
    return Report("Plane Poiseuille flow (Navier-Stokes, skewed P2/P1 mesh)",
                  ["quantity", "value", "limit"], rows,
                  data={"max_rel_error": r["max_rel_error"],
                        "flow_rate_rel_error": r["flow_rate_rel_error"],
                        "pressure_rel_error": r["pressure_rel_error"], "dofs": r["dofs"]},
                  notes=[f"{r['dofs']} DOFs, {r['iterations']} iterations"])


def verify_couette_poiseuille(**_) -> Report:
    """Moving bottom wall (the spool) plus a pressure gradient: exact superposition."""
    r = channel_study(U_bottom=1.7)
    rows = [["max |u_h - u| / max u", r["max_rel_error"], 1e-10],
            ["|Q_h / Q - 1|", r["flow_rate_rel_error"], 1e-10]]
    return Report("Couette-Poiseuille flow (moving wall + pressure gradient)",
                  ["quantity", "value", "limit"], rows,
                  data={"max_rel_error": r["max_rel_error"],
                        "flow_rate_rel_error": r["flow_rate_rel_error"], "dofs": r["dofs"]})


# ---------------------------------------------------------------------------------------
# manufactured solution on a quadrilateral (non-rectangular) domain

_QUAD = np.array([[0.0, 0.0], [1.0, 0.1], [1.2, 1.0], [0.1, 0.8]])
_MS_RHO, _MS_MU = 2.0, 0.5


def _ms_fields(x, y):
    """Exact u = curl ψ with ψ = sin(πx) sin(πy)/π², p = cos(πx) sin(πy); derivatives."""
    pi = math.pi
    sx, cx, sy, cy = np.sin(pi * x), np.cos(pi * x), np.sin(pi * y), np.cos(pi * y)
    ux, uy = sx * cy / pi, -cx * sy / pi            # ψ_y, −ψ_x
    dux = (cx * cy, -sx * sy)                        # ∂x ux, ∂y ux
    duy = (sx * sy, -cx * cy)                        # ∂x uy, ∂y uy
    lap = (-2 * pi ** 2 * ux, -2 * pi ** 2 * uy)
    p = cx * sy
    dp = (-pi * sx * sy, pi * cx * cy)
    return ux, uy, dux, duy, lap, p, dp


def _ms_force(X):
    x, y = X[0], X[1]
    ux, uy, dux, duy, lap, p, dp = _ms_fields(x, y)
    fx = _MS_RHO * (ux * dux[0] + uy * dux[1]) - _MS_MU * lap[0] + dp[0]
    fy = _MS_RHO * (ux * duy[0] + uy * duy[1]) - _MS_MU * lap[1] + dp[1]
    return np.array([fx, fy])


def _ms_traction(X):
    """Pseudo-traction (μ ∂u/∂n − p n) on the right edge of the quadrilateral."""
    x, y = X[0], X[1]
    ux, uy, dux, duy, lap, p, dp = _ms_fields(x, y)
    e = _QUAD[2] - _QUAD[1]
    n = np.array([e[1], -e[0]]) / np.hypot(*e)
    gx = _MS_MU * (dux[0] * n[0] + dux[1] * n[1]) - p * n[0]
    gy = _MS_MU * (duy[0] * n[0] + duy[1] * n[1]) - p * n[1]
    return np.array([gx, gy])


def _quad_mesh(n: int):
    """Structured mesh of the bilinear image of the unit square onto ``_QUAD``."""
    xs = np.linspace(0, 1, n + 1)
    pts, tris = tensor_union_mesh(xs, xs, lambda x, y: np.ones_like(x, dtype=bool))
    s, t = pts[:, 0], pts[:, 1]
    P = ((1 - s) * (1 - t))[:, None] * _QUAD[0] + (s * (1 - t))[:, None] * _QUAD[1] \
        + (s * t)[:, None] * _QUAD[2] + ((1 - s) * t)[:, None] * _QUAD[3]
    mesh = skfem_mesh(P, tris)
    # tag by the reference coordinates of the facet midpoints
    f = mesh.facets
    ref = np.column_stack([s, t])
    mid = 0.5 * (ref[f[0]] + ref[f[1]])
    bf = mesh.boundary_facets()
    right = bf[np.abs(mid[bf, 0] - 1.0) < 1e-12]
    rest = np.setdiff1d(bf, right)
    return mesh.with_boundaries({"right": right, "dirichlet": rest})


def convergence_study(levels=(4, 8, 16), linear_solver: str = "auto") -> dict:
    """Manufactured steady Navier–Stokes solution (ρ = 2, μ = 0.5) on a quadrilateral,
    Dirichlet on three sides, the exact pseudo-traction on the fourth.

    Errors: velocity L2 and H1-seminorm, pressure L2; rates are the least-squares slopes of
    log(error) against log(h) over all levels.
    """
    hs, eu, eh, ep, dofs, secs = [], [], [], [], [], []

    @Functional
    def err_u(w):
        ux, uy, dux, duy, lap, p, dp = _ms_fields(w.x[0], w.x[1])
        return (w["u"][0] - ux) ** 2 + (w["u"][1] - uy) ** 2

    @Functional
    def err_grad(w):
        ux, uy, dux, duy, lap, p, dp = _ms_fields(w.x[0], w.x[1])
        g = w["u"].grad
        return ((g[0, 0] - dux[0]) ** 2 + (g[0, 1] - dux[1]) ** 2
                + (g[1, 0] - duy[0]) ** 2 + (g[1, 1] - duy[1]) ** 2)

    @Functional
    def err_p(w):
        ux, uy, dux, duy, lap, p, dp = _ms_fields(w.x[0], w.x[1])
        return (w["p"] - p) ** 2

    for n in levels:
        t0 = time.perf_counter()
        mesh = _quad_mesh(n)
        space = TaylorHoodSpace(mesh)
        b = mesh.boundaries

        def exact_u(X):
            ux, uy, *_ = _ms_fields(X[0], X[1])
            return np.array([ux, uy])

        bc = BoundaryData(dirichlet=[(b["dirichlet"], exact_u)],
                          traction=[(b["right"], _ms_traction)])
        u, p, _, rep = solve_steady(space, bc, mu=_MS_MU, rho=_MS_RHO, navier_stokes=True,
                                    body_force=_ms_force, linear_solver=linear_solver)
        secs.append(time.perf_counter() - t0)
        bu = TaylorHoodSpace(mesh, intorder=8)
        eu.append(math.sqrt(err_u.assemble(bu.basis_u, u=bu.basis_u.interpolate(u))))
        eh.append(math.sqrt(err_grad.assemble(bu.basis_u, u=bu.basis_u.interpolate(u))))
        ep.append(math.sqrt(err_p.assemble(bu.basis_p, p=bu.basis_p.interpolate(p))))
        hs.append(1.0 / n)
        dofs.append(rep.n_dofs)

    def rate(e):
        return float(np.polyfit(np.log(hs), np.log(e), 1)[0])

    return {"levels": [{"n": n, "h": h, "dofs": d, "seconds": s, "velocity_L2": a,
                        "velocity_H1": bb, "pressure_L2": c}
                       for n, h, d, s, a, bb, c in zip(levels, hs, dofs, secs, eu, eh, ep)],
            "rate_velocity_L2": rate(eu), "rate_velocity_H1": rate(eh),
            "rate_pressure_L2": rate(ep)}


def verify_convergence(**_) -> Report:
    """Manufactured Navier–Stokes solution on a quadrilateral: P2/P1 rates ≈ 3, 2, 2."""
    r = convergence_study(levels=(4, 8, 16, 32))
    rows = [[lv["n"], lv["dofs"], lv["seconds"], lv["velocity_L2"], lv["velocity_H1"],
             lv["pressure_L2"]] for lv in r["levels"]]
    rows.append(["rate", "", "", r["rate_velocity_L2"], r["rate_velocity_H1"],
                 r["rate_pressure_L2"]])
    return Report("Manufactured steady Navier-Stokes solution on a quadrilateral (P2/P1)",
                  ["cells/side", "dofs", "seconds", "|u-u_h|_L2", "|u-u_h|_H1",
                   "|p-p_h|_L2"], rows,
                  data={k: r[k] for k in ("rate_velocity_L2", "rate_velocity_H1",
                                          "rate_pressure_L2", "levels")},
                  notes=["expected rates: 3 (velocity L2), 2 (velocity H1), 2 (pressure L2); "
                         "least-squares slopes over all levels"])


# ---------------------------------------------------------------------------------------
# DFG 2D-1 (Schäfer & Turek 1996; reference values of Nabh 1998 / John 2004)

ST_REFERENCE = {"cd": 5.57953523384, "cl": 0.010618948146, "dp": 0.11752016697}
ST_DEFAULT_LEVELS = (8, 16, 32, 48)
ST_FAST_LEVELS = (8, 16, 24)


def schaefer_turek_level(n_side: int, linear_solver: str = "auto") -> dict:
    """Solve DFG 2D-1 (Re = 20) on the level-``n_side`` mesh; drag and lift by the volume
    (variational) formula, Δp from the P1 pressure at the front and back vertices.

    Volume formula (John 2004): with ``v_d`` the P2 function equal to (1, 0) at the cylinder
    DOFs and 0 elsewhere,

    .. math:: c_d = -\\frac{2}{\\rho U_m^2 D}\\left[\\mu a(u_h, v_d)
              + \\rho c(u_h; u_h, v_d) + b(v_d, p_h)\\right],

    and ``c_l`` likewise with (0, 1); ``U_m = 0.2`` m/s, ``D = 0.1`` m.
    """
    from ...geometry.cylinder import HEIGHT, cylinder_channel
    t0 = time.perf_counter()
    domain = cylinder_channel(n_side)
    mesh = domain.mesh
    b = domain.boundaries
    rho, mu, U = 1.0, 1e-3, 0.3

    def inflow(X):
        return np.array([4 * U * X[1] * (HEIGHT - X[1]) / HEIGHT ** 2, 0 * X[1]])

    space = TaylorHoodSpace(mesh)
    bc = BoundaryData(dirichlet=[(b["wall"], (0.0, 0.0)), (b["cylinder"], (0.0, 0.0)),
                                 (b["inlet"], inflow)],
                      pressure=[(b["outlet"], 0.0)], backflow=[b["outlet"]])
    u, p, _, rep = solve_steady(space, bc, mu=mu, rho=rho, navier_stokes=True,
                                linear_solver=linear_solver)
    f = space.forms
    bu, bp = space.basis_u, space.basis_p
    A = asm(f["viscous"], bu)
    B = asm(f["divergence"], bu, bp)
    C = asm(f["convection"], bu, wind=bu.interpolate(u))
    momentum = mu * (A @ u) + rho * (C @ u) + B.T @ p
    cyl = space.velocity_dofs(b["cylinder"])
    coef = 2.0 / (rho * (2.0 * U / 3.0) ** 2 * 0.1)
    forces = []
    for k in (0, 1):
        v = np.zeros(space.n_u)
        sel = cyl[space.component[cyl] == k]
        v[sel] = 1.0
        forces.append(-coef * float(v @ momentum))
    front, back = domain.info["front"], domain.info["back"]
    dp = float(p[bp.nodal_dofs[0][front]] - p[bp.nodal_dofs[0][back]])
    seconds = time.perf_counter() - t0
    cd, cl = forces
    ref = ST_REFERENCE
    return {"n_side": n_side, "dofs": rep.n_dofs, "seconds": seconds, "cd": cd, "cl": cl,
            "dp": dp, "cd_rel_error": abs(cd / ref["cd"] - 1), "cl_rel_error": abs(cl / ref["cl"] - 1),
            "dp_rel_error": abs(dp / ref["dp"] - 1), "iterations": rep.iterations,
            "residual": rep.residuals[-1], "seconds_solve": rep.seconds_solve}


def schaefer_turek_study(levels=ST_DEFAULT_LEVELS, linear_solver: str = "auto") -> list:
    """:func:`schaefer_turek_level` on each level."""
    return [schaefer_turek_level(n, linear_solver) for n in levels]


def verify_schaefer_turek(levels=ST_DEFAULT_LEVELS, **_) -> Report:
    """DFG 2D-1 error against run time over refinement levels (finest: the default limit)."""
    res = schaefer_turek_study(levels)
    cols = ["n_side", "dofs", "seconds", "cd", "cl", "dp", "cd_err", "cl_err", "dp_err"]
    rows = [[r["n_side"], r["dofs"], r["seconds"], r["cd"], r["cl"], r["dp"],
             r["cd_rel_error"], r["cl_rel_error"], r["dp_rel_error"]] for r in res]
    keys = ("dofs", "seconds", "cd", "cl", "dp", "cd_rel_error", "cl_rel_error",
            "dp_rel_error")
    return Report("DFG 2D-1 (Re = 20): drag/lift by the volume formula, P2/P1, curved P2 "
                  "cylinder", cols, rows,
                  data={"levels": [{k: r[k] for k in keys} | {"n_side": r["n_side"]}
                                   for r in res], "reference": ST_REFERENCE},
                  notes=[f"reference cd {ST_REFERENCE['cd']}, cl {ST_REFERENCE['cl']}, "
                         f"dp {ST_REFERENCE['dp']}; limits on the finest level: cd, dp ≤ 1e-3,"
                         " cl ≤ 2e-2"])


# ---------------------------------------------------------------------------------------
# leakage of a plain land against the lubrication formulas

LEAKAGE_GAPS = (15e-6, 10e-6, 5e-6, 2.5e-6)


def annulus_flow_rate(R1: float, R2: float, dp: float, mu: float, L: float) -> float:
    """Exact Poiseuille flow rate of a concentric annulus R1 < r < R2 (m³/s):

    .. math:: Q = \\frac{\\pi \\Delta p}{8 \\mu L}\\left[R_2^4 - R_1^4
              - \\frac{(R_2^2 - R_1^2)^2}{\\ln(R_2/R_1)}\\right],

    which tends to the thin-gap formula Q = π d c³ Δp / (12 μ L) as c = R2 − R1 → 0.
    """
    return math.pi * dp / (8 * mu * L) * (R2 ** 4 - R1 ** 4
                                          - (R2 ** 2 - R1 ** 2) ** 2 / math.log(R2 / R1))


def leakage_study(gaps=LEAKAGE_GAPS, land_length: float = 1e-3, delta_p: float = 1e6,
                  temperature: float = 393.15) -> list:
    """Stokes leakage of the plain-land scene (planar and axisymmetric) at several gaps.

    Planar reference Q = w h³ Δp / (12 μ L); axisymmetric reference: the exact concentric
    annulus (:func:`annulus_flow_rate`). The scene adds the entrance and exit losses of
    the chambers, so the relative error should fall like h / L.
    """
    from ...flow.solver import PressureDrive, solve
    from ...geometry.scenes import plain_land
    fl = fuel(temperature)
    out = []
    for h in gaps:
        row = {"gap": h, "L_over_h": land_length / h}
        for ax in (False, True):
            d = plain_land(gap=h, land_length=land_length, axisymmetric=ax)
            t0 = time.perf_counter()
            field = solve(d, fl, PressureDrive(delta_p), navier_stokes=False)
            q = field.leakage_flow_rate()
            p = d.params
            if ax:
                q_ref = annulus_flow_rate(p.y_land, p.y_sleeve, delta_p, fl.mu, land_length)
                row["thin_gap_flow_rate"] = (math.pi * 2 * p.spool_radius * h ** 3 * delta_p
                                             / (12 * fl.mu * land_length))
            else:
                q_ref = p.planar_width * h ** 3 * delta_p / (12 * fl.mu * land_length)
            key = "axisymmetric" if ax else "planar"
            row[f"{key}_flow_rate"] = q
            row[f"{key}_reference"] = q_ref
            row[f"{key}_rel_error"] = abs(q / q_ref - 1)
            row[f"{key}_seconds"] = time.perf_counter() - t0
            row[f"{key}_dofs"] = field.report.n_dofs
        out.append(row)
    return out


def verify_leakage(**_) -> Report:
    """Plain-land leakage against the lubrication formulas at several gaps."""
    rows_d = leakage_study()
    cols = ["gap_um", "L/h", "Q_planar", "err_planar", "Q_axisym", "err_axisym"]
    rows = [[r["gap"] * 1e6, r["L_over_h"], r["planar_flow_rate"], r["planar_rel_error"],
             r["axisymmetric_flow_rate"], r["axisymmetric_rel_error"]] for r in rows_d]
    errs = [r["axisymmetric_rel_error"] for r in rows_d]
    errp = [r["planar_rel_error"] for r in rows_d]
    falling = all(a > b for a, b in zip(errp, errp[1:])) and \
        all(a > b for a, b in zip(errs, errs[1:]))
    return Report("Plain-land leakage vs lubrication (planar: w h^3 dp / 12 mu L; "
                  "axisymmetric: exact concentric annulus), Stokes, RP-3 at 120 C, dp 1 MPa",
                  cols, rows,
                  data={"levels": rows_d, "error_falls_with_L_over_h": falling,
                        "gaps": [r["gap"] for r in rows_d],
                        "planar_rel_error": errp, "axisymmetric_rel_error": errs},
                  notes=["the error is the entrance/exit loss of the chambers: it falls as "
                         "L/h grows"])
