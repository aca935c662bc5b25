"""Continuum results as VTU files (ParaView): the mesh with displacement and von Mises at its vertices
(of a half model, ``mirror``: the whole body, the half and its mirror image joined on the plane)."""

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
        mirror = getattr(result, "mirror", None)
        if mirror is not None:
            points, cells, disp, vm = _whole_body(mirror, mesh, disp, vm)
    out = meshio.Mesh(points, cells, point_data={"displacement": disp, "von_mises": vm})
    with tempfile.TemporaryDirectory() as tmp:  # meshio writes to a named file only
        path = Path(tmp) / "field.vtu"
        meshio.write(path, out, file_format="vtu")
        return path.read_bytes()


def _whole_body(mirror, mesh, disp: np.ndarray, vm: np.ndarray):
    """(points, cells, displacement, von Mises) of the half model's mesh and its mirror image, which
    share the vertices on the plane; the image's tetrahedra are renumbered to keep their orientation."""
    n = mesh.p.shape[1]
    off = np.flatnonzero(~mirror.on_plane(mesh))
    image = np.arange(n)  # each vertex's image: itself on the plane, a new vertex elsewhere
    image[off] = n + np.arange(off.size)
    points = np.vstack([mesh.p.T, mirror.reflect(mesh.p[:, off]).T])
    tets = mesh.t.T.astype(np.int64)
    mirrored = image[tets][:, [1, 0, 2, 3]]  # a reflection turns a tetrahedron inside out: swap two
    disp_image = mirror.reflect(disp[off].T, vector=True).T
    return (points, [("tetra", np.vstack([tets, mirrored]))], np.vstack([disp, disp_image]),
            np.concatenate([vm, vm[off]]))
