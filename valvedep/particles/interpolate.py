"""Evaluation of the Taylor–Hood field at a located point: P2 velocity, its gradient and
Laplacian, the P1 pressure gradient, and P1 interpolation of vertex data.

P2 shape functions in barycentric coordinates (λ0, λ1, λ2), node order of
``FieldArrays.elem_p2`` = ``[v0, v1, v2, m01, m12, m20]``::

    N_i   = λ_i (2 λ_i − 1)          i = 0, 1, 2
    N_01  = 4 λ0 λ1,  N_12 = 4 λ1 λ2,  N_20 = 4 λ2 λ0

with ∇N_i = (4 λ_i − 1) ∇λ_i, ∇N_ij = 4 (λ_j ∇λ_i + λ_i ∇λ_j), ∇²N_i = 4 |∇λ_i|²,
∇²N_ij = 8 ∇λ_i·∇λ_j (the ∇λ are constant per element: ∇λ1, ∇λ2 are the rows of J⁻¹).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def _grad_lambda(e, inv):
    g1x = inv[e, 0]
    g1y = inv[e, 1]
    g2x = inv[e, 2]
    g2y = inv[e, 3]
    return -g1x - g2x, -g1y - g2y, g1x, g1y, g2x, g2y


@njit(cache=True)
def p2_velocity(e, l1, l2, inv, elem_p2, velocity):
    """P2 velocity and its gradient at barycentric (λ1, λ2) of element e.

    Returns
    -------
    (ux, uy, dux_dx, dux_dy, duy_dx, duy_dy) : m/s and 1/s
    """
    l0 = 1.0 - l1 - l2
    g0x, g0y, g1x, g1y, g2x, g2y = _grad_lambda(e, inv)
    n0 = l0 * (2.0 * l0 - 1.0)
    n1 = l1 * (2.0 * l1 - 1.0)
    n2 = l2 * (2.0 * l2 - 1.0)
    n3 = 4.0 * l0 * l1
    n4 = 4.0 * l1 * l2
    n5 = 4.0 * l2 * l0
    a0 = 4.0 * l0 - 1.0
    a1 = 4.0 * l1 - 1.0
    a2 = 4.0 * l2 - 1.0
    dn0x = a0 * g0x
    dn0y = a0 * g0y
    dn1x = a1 * g1x
    dn1y = a1 * g1y
    dn2x = a2 * g2x
    dn2y = a2 * g2y
    dn3x = 4.0 * (l1 * g0x + l0 * g1x)
    dn3y = 4.0 * (l1 * g0y + l0 * g1y)
    dn4x = 4.0 * (l2 * g1x + l1 * g2x)
    dn4y = 4.0 * (l2 * g1y + l1 * g2y)
    dn5x = 4.0 * (l0 * g2x + l2 * g0x)
    dn5y = 4.0 * (l0 * g2y + l2 * g0y)
    i0 = elem_p2[e, 0]
    i1 = elem_p2[e, 1]
    i2 = elem_p2[e, 2]
    i3 = elem_p2[e, 3]
    i4 = elem_p2[e, 4]
    i5 = elem_p2[e, 5]
    ux = (n0 * velocity[i0, 0] + n1 * velocity[i1, 0] + n2 * velocity[i2, 0]
          + n3 * velocity[i3, 0] + n4 * velocity[i4, 0] + n5 * velocity[i5, 0])
    uy = (n0 * velocity[i0, 1] + n1 * velocity[i1, 1] + n2 * velocity[i2, 1]
          + n3 * velocity[i3, 1] + n4 * velocity[i4, 1] + n5 * velocity[i5, 1])
    uxx = (dn0x * velocity[i0, 0] + dn1x * velocity[i1, 0] + dn2x * velocity[i2, 0]
           + dn3x * velocity[i3, 0] + dn4x * velocity[i4, 0] + dn5x * velocity[i5, 0])
    uxy = (dn0y * velocity[i0, 0] + dn1y * velocity[i1, 0] + dn2y * velocity[i2, 0]
           + dn3y * velocity[i3, 0] + dn4y * velocity[i4, 0] + dn5y * velocity[i5, 0])
    uyx = (dn0x * velocity[i0, 1] + dn1x * velocity[i1, 1] + dn2x * velocity[i2, 1]
           + dn3x * velocity[i3, 1] + dn4x * velocity[i4, 1] + dn5x * velocity[i5, 1])
    uyy = (dn0y * velocity[i0, 1] + dn1y * velocity[i1, 1] + dn2y * velocity[i2, 1]
           + dn3y * velocity[i3, 1] + dn4y * velocity[i4, 1] + dn5y * velocity[i5, 1])
    return ux, uy, uxx, uxy, uyx, uyy


@njit(cache=True)
def p2_laplacian(e, inv, elem_p2, velocity):
    """Cartesian Laplacian (∇²ux, ∇²uy) of the P2 velocity, constant in element e, 1/(m·s)."""
    g0x, g0y, g1x, g1y, g2x, g2y = _grad_lambda(e, inv)
    c0 = 4.0 * (g0x * g0x + g0y * g0y)
    c1 = 4.0 * (g1x * g1x + g1y * g1y)
    c2 = 4.0 * (g2x * g2x + g2y * g2y)
    c3 = 8.0 * (g0x * g1x + g0y * g1y)
    c4 = 8.0 * (g1x * g2x + g1y * g2y)
    c5 = 8.0 * (g2x * g0x + g2y * g0y)
    lx = 0.0
    ly = 0.0
    for k, c in ((0, c0), (1, c1), (2, c2), (3, c3), (4, c4), (5, c5)):
        i = elem_p2[e, k]
        lx += c * velocity[i, 0]
        ly += c * velocity[i, 1]
    return lx, ly


@njit(cache=True)
def p1_gradient(e, inv, elements, values):
    """Gradient of the P1 interpolant of vertex ``values`` in element e (constant)."""
    g0x, g0y, g1x, g1y, g2x, g2y = _grad_lambda(e, inv)
    v0 = values[elements[e, 0]]
    v1 = values[elements[e, 1]]
    v2 = values[elements[e, 2]]
    return g0x * v0 + g1x * v1 + g2x * v2, g0y * v0 + g1y * v1 + g2y * v2


@njit(cache=True)
def p1_value(e, l1, l2, elements, values):
    """P1 interpolant of vertex ``values`` at barycentric (λ1, λ2) of element e."""
    return ((1.0 - l1 - l2) * values[elements[e, 0]] + l1 * values[elements[e, 1]]
            + l2 * values[elements[e, 2]])
