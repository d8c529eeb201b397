"""Point location and P2/P1 evaluation on the flat arrays of a :class:`FieldArrays`.

A uniform background grid of bins over the mesh bounding box lists the elements whose
bounding box overlaps each bin; a point is tested (barycentric coordinates) against the
elements of its bin only. Used by :meth:`FlowField.evaluate`; the tracker has its own numba
kernels over the same arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass
class BinGrid:
    """Elements per bin of a uniform grid (CSR layout).

    Attributes
    ----------
    origin : (2,) float64, m ; spacing : (2,) float64, m ; shape : (nx, ny)
    start : (nx*ny + 1,) int64 ; items : (n_entries,) int64 element indices
    """

    origin: np.ndarray
    spacing: np.ndarray
    shape: tuple
    start: np.ndarray
    items: np.ndarray


def build_bins(vertices: np.ndarray, elements: np.ndarray, bins_per_element: float = 1.0
               ) -> BinGrid:
    """Bin the elements of a triangle mesh (about ``bins_per_element`` bins per element)."""
    tri = vertices[elements]                          # (ne, 3, 2)
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    origin = vertices.min(axis=0)
    extent = np.maximum(vertices.max(axis=0) - origin, 1e-300)
    ne = len(elements)
    nb = max(1.0, bins_per_element * ne)
    aspect = extent[0] / extent[1]
    nx = int(np.clip(np.sqrt(nb * aspect), 1, 4096))
    ny = int(np.clip(nb / nx, 1, 4096))
    spacing = extent / np.array([nx, ny]) * (1 + 1e-12)
    i0 = np.clip(((lo - origin) / spacing).astype(np.int64), 0, [nx - 1, ny - 1])
    i1 = np.clip(((hi - origin) / spacing).astype(np.int64), 0, [nx - 1, ny - 1])
    cx, cy = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
    counts = cx * cy
    elem = np.repeat(np.arange(ne), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    bx = i0[elem, 0] + local % cx[elem]
    by = i0[elem, 1] + local // cx[elem]
    bin_id = bx * ny + by
    order = np.argsort(bin_id, kind="stable")
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    np.add.at(start, bin_id + 1, 1)
    return BinGrid(origin=origin, spacing=spacing, shape=(nx, ny), start=np.cumsum(start),
                   items=elem[order].astype(np.int64))


def locate(points: np.ndarray, vertices: np.ndarray, elements: np.ndarray, bins: BinGrid,
           tol: float = 1e-10):
    """Element and barycentric coordinates of each point (element -1 when outside).

    Returns
    -------
    element : (n,) int64 ; lam : (n, 3) float64
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    n = len(points)
    nx, ny = bins.shape
    ij = np.floor((points - bins.origin) / bins.spacing).astype(np.int64)
    valid = (ij[:, 0] >= 0) & (ij[:, 0] < nx) & (ij[:, 1] >= 0) & (ij[:, 1] < ny)
    b = np.where(valid, ij[:, 0] * ny + ij[:, 1], 0)
    s, e = bins.start[b], bins.start[b + 1]
    cnt = np.where(valid, e - s, 0)
    pid = np.repeat(np.arange(n), cnt)
    off = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    cand = bins.items[s[pid] + off]
    p0, p1, p2 = (vertices[elements[cand, k]] for k in range(3))
    q = points[pid]
    d1, d2, dq = p1 - p0, p2 - p0, q - p0
    det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    l1 = (dq[:, 0] * d2[:, 1] - dq[:, 1] * d2[:, 0]) / det
    l2 = (d1[:, 0] * dq[:, 1] - d1[:, 1] * dq[:, 0]) / det
    l0 = 1.0 - l1 - l2
    inside = (l0 >= -tol) & (l1 >= -tol) & (l2 >= -tol)
    element = -np.ones(n, dtype=np.int64)
    lam = np.zeros((n, 3))
    hit = np.nonzero(inside)[0][::-1]               # reversed: the first candidate wins
    element[pid[hit]] = cand[hit]
    lam[pid[hit]] = np.column_stack([l0[hit], l1[hit], l2[hit]])
    return element, lam


def p2_shape(lam: np.ndarray) -> np.ndarray:
    """P2 Lagrange shape functions at barycentric ``lam`` (n, 3), order
    ``[v0, v1, v2, m01, m12, m20]``: ``λ_i(2λ_i − 1)`` and ``4 λ_i λ_j``."""
    l0, l1, l2 = lam.T
    return np.column_stack([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                            4 * l0 * l1, 4 * l1 * l2, 4 * l2 * l0])


def evaluate_arrays(arrays, points: np.ndarray, bins: BinGrid):
    """Velocity (n, 2) and pressure (n,) of a :class:`FieldArrays` at ``points`` (n, 2).

    Raises
    ------
    InputError
        If a point lies outside the mesh (names the first such point).
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    if points.ndim != 2 or points.shape[1] != 2:
        raise InputError(f"points must have shape (n, 2), got {points.shape}")
    elem, lam = locate(points, arrays.vertices, arrays.elements, bins)
    if np.any(elem < 0):
        k = int(np.nonzero(elem < 0)[0][0])
        raise InputError(f"point {points[k].tolist()} (index {k}) lies outside the fluid "
                         f"domain; {int((elem < 0).sum())} of {len(points)} points are outside")
    N = p2_shape(lam)
    vel = np.einsum("nk,nkc->nc", N, arrays.velocity[arrays.elem_p2[elem]])
    pres = np.einsum("nk,nk->n", lam, arrays.pressure[arrays.elements[elem]])
    return vel, pres
