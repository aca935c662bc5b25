"""Continuum results as VTU files (ParaView): the mesh with displacement and von Mises at its vertices."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np


def vtu_bytes(result) -> bytes:
    """The continuum result's mesh with displacement and von Mises (at vertices), as VTU (meshio)."""
    import meshio

    mesh = result.mesh
    vm = result.von_mises_nodal()[result.basis.nodal_dofs[0]]
    if mesh.dim() == 2:
        points = np.column_stack([mesh.p.T, np.zeros(mesh.p.shape[1])])
        disp = np.column_stack([result.displacement, np.zeros(mesh.p.shape[1])])
        cells = [("triangle", mesh.t.T.astype(np.int64))]
    else:
        points, disp = mesh.p.T, result.displacement
        cells = [("tetra", mesh.t.T.astype(np.int64))]
    out = meshio.Mesh(points, cells, point_data={"displacement": disp, "von_mises": vm})
    with tempfile.TemporaryDirectory() as tmp:  # meshio writes to a named file only
        path = Path(tmp) / "field.vtu"
        meshio.write(path, out, file_format="vtu")
        return path.read_bytes()
