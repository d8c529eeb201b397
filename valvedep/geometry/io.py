"""meshio export of meshes and fields (VTU and XDMF; the format follows the file suffix)."""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from ..errors import InputError

FORMATS = {".vtu": "vtu", ".xdmf": "xdmf"}


def _format(path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"mesh file {str(path)!r}: suffix {suffix!r} is not supported; "
                         f"allowed: {', '.join(FORMATS)}")
    return FORMATS[suffix]


def _xyz(points: np.ndarray) -> np.ndarray:
    return np.column_stack([points, np.zeros(len(points))])


def write_mesh(domain, path) -> None:
    """Write the triangles of ``domain`` and its tagged boundary facets.

    Cell blocks: ``triangle`` (the fluid) and ``line`` (boundary facets); cell data
    ``boundary_tag`` is 0 on triangles and ``1 + k`` on a facet of the k-th name of
    ``sorted(domain.boundaries)`` (recorded in the field data ``tag:<name>``).
    """
    fmt = _format(path)
    names = sorted(domain.boundaries)
    lines, tags = [], []
    for k, name in enumerate(names):
        f = domain.boundaries[name]
        lines.append(domain.mesh.facets[:, f].T)
        tags.append(np.full(len(f), k + 1))
    cells = [("triangle", domain.triangles)]
    data = [np.zeros(len(domain.triangles), dtype=np.int64)]
    if lines:
        cells.append(("line", np.vstack(lines).astype(np.int64)))
        data.append(np.concatenate(tags).astype(np.int64))
    mesh = meshio.Mesh(_xyz(domain.vertices), cells, cell_data={"boundary_tag": data})
    if fmt == "vtu":
        mesh.field_data = {f"tag:{n}": np.array([k + 1, 1]) for k, n in enumerate(names)}
    meshio.write(str(path), mesh, file_format=fmt)


def write_field(path, nodes: np.ndarray, elem_p2: np.ndarray, point_data: dict) -> None:
    """Write P2 nodal fields on quadratic triangles (``triangle6``).

    ``elem_p2`` is ``[v0, v1, v2, m01, m12, m20]``, the VTK/XDMF quadratic-triangle order.
    Vector fields of shape (n, 2) are padded to 3 components.
    """
    fmt = _format(path)
    data = {}
    for name, arr in point_data.items():
        arr = np.asarray(arr, dtype=np.float64)
        data[name] = _xyz(arr) if arr.ndim == 2 and arr.shape[1] == 2 else arr
    mesh = meshio.Mesh(_xyz(nodes), [("triangle6", np.asarray(elem_p2, dtype=np.int64))],
                       point_data=data)
    meshio.write(str(path), mesh, file_format=fmt)


def read_mesh(path) -> meshio.Mesh:
    """Read a file written by :func:`write_mesh` or :func:`write_field` back with meshio."""
    _format(path)
    return meshio.read(str(path))
