"""Mesh export of the phalanges: deterministic binary STL per part, a 3MF of all three parts, and
the assembled finger at any pose (CD, DG).

Functions return bytes; the pipeline writes files atomically. STL bytes are pure functions of
the design (the same parameters give byte-identical files). The 3MF is trimesh's (it needs lxml)
and carries random UUIDs, so it is not byte-identical.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import trimesh
from manifold3d import Manifold

from linkfinger.cad import kinematics, solids
from linkfinger.cad.solids_profiles import PART_FRAME, PART_NAMES


def to_trimesh(solid: Manifold) -> trimesh.Trimesh:
    """float64 trimesh of a manifold, unprocessed (merging vertices can break a valid manifold)."""
    mesh = solid.to_mesh64()
    return trimesh.Trimesh(
        vertices=np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3],
        faces=np.asarray(mesh.tri_verts, dtype=np.int64),
        process=False,
    )


def part_mesh(design, part: str, segments: int | None = None) -> trimesh.Trimesh:
    """The mesh of one part in its own frame (see cad.solids)."""
    return to_trimesh(solids.build_part(design, part, segments))


def part_stl(design, part: str, segments: int | None = None) -> bytes:
    """Binary STL of one part in its own frame; byte-identical for identical parameters."""
    return part_mesh(design, part, segments).export(file_type="stl")


def parts_3mf(design, segments: int | None = None, spacing: float = 5.0) -> bytes:
    """One 3MF holding the three parts in print layout: each part shifted (not rotated) along y so
    their bounding boxes are ``spacing`` mm apart."""
    objects, offset = [], 0.0
    for part in PART_NAMES:
        mesh = part_mesh(design, part, segments)
        lo, hi = mesh.bounds
        objects.append((part, mesh.vertices + np.array([0.0, offset - lo[1], 0.0]), mesh.faces))
        offset += (hi[1] - lo[1]) + spacing
    return threemf_bytes(objects)


def assembly(design, cd: float, dg: float, segments: int | None = None) -> dict[str, Manifold]:
    """The three solids placed in the global frame at string lengths (CD, DG) in mm."""
    p = kinematics.pose(design.linkage, cd, dg)
    transforms = kinematics.frames(design.linkage, p.theta1, p.theta2)
    built = solids.build_parts(design, segments)
    return {part: solids.placed(built[part], transforms[PART_FRAME[part]]) for part in PART_NAMES}


def assembly_3mf(design, cd: float, dg: float, segments: int | None = None) -> bytes:
    """3MF of the assembled finger at (CD, DG), one object per part."""
    objects = []
    for part, solid in assembly(design, cd, dg, segments).items():
        mesh = to_trimesh(solid)
        objects.append((part, mesh.vertices, mesh.faces))
    return threemf_bytes(objects)


def assembly_stl(design, cd: float, dg: float, segments: int | None = None) -> bytes:
    """Binary STL of the assembled finger at (CD, DG): the three closed shells in one file."""
    meshes = [to_trimesh(s) for s in assembly(design, cd, dg, segments).values()]
    vertices, faces, base = [], [], 0
    for mesh in meshes:
        vertices.append(mesh.vertices)
        faces.append(mesh.faces + base)
        base += len(mesh.vertices)
    combined = trimesh.Trimesh(np.vstack(vertices), np.vstack(faces), process=False)
    return combined.export(file_type="stl")


def threemf_bytes(objects) -> bytes:
    """A 3MF of ``objects`` = [(name, vertices (n, 3) mm, faces (m, 3) CCW outward)], by trimesh.

    3MF packages carry random UUIDs, so unlike the STL they are not byte-identical between runs.
    """
    scene = trimesh.Scene()
    for name, vertices, faces in objects:
        mesh = trimesh.Trimesh(np.asarray(vertices, dtype=float), np.asarray(faces), process=False)
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    return scene.export(file_type="3mf")


def write_parts(design, directory, segments: int | None = None) -> dict[str, Path]:
    """Write <part>.stl for each part and parts.3mf into ``directory``, each atomically."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = {}
    for part in PART_NAMES:
        written[part] = _write_atomic(directory / f"{part}.stl", part_stl(design, part, segments))
    written["3mf"] = _write_atomic(directory / "parts.3mf", parts_3mf(design, segments))
    return written


def _write_atomic(path: Path, data: bytes) -> Path:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
