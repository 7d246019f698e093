"""Draped meshes per garment as OBJ, PLY and GLB with per-vertex colours (through trimesh)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import trimesh

from kb.errors import InputError

FORMATS = ("obj", "ply", "glb")

PALETTE = np.array([[214, 96, 77], [67, 147, 195], [120, 180, 90], [240, 190, 70], [150, 110, 190],
                    [90, 190, 190], [200, 120, 170], [140, 140, 140]], dtype=np.uint8)
"""RGB colours by layer (0 = innermost), cycled."""


def garment_meshes(positions: np.ndarray, triangles: np.ndarray, garment_id: np.ndarray,
                   layer: np.ndarray) -> dict[int, trimesh.Trimesh]:
    """One mesh per garment id (positions in metres), vertices coloured by their layer."""
    colours = np.column_stack([PALETTE[layer % len(PALETTE)], np.full(len(layer), 255, np.uint8)])
    meshes = {}
    for gid in np.unique(garment_id):
        faces = triangles[np.all(garment_id[triangles] == gid, axis=1)]
        mesh = trimesh.Trimesh(positions, faces, vertex_colors=colours, process=False)
        mesh.remove_unreferenced_vertices()
        meshes[int(gid)] = mesh
    return meshes


def export_garments(out_dir: str | Path, positions: np.ndarray, triangles: np.ndarray,
                    garment_id: np.ndarray, layer: np.ndarray, names: Sequence[str] | None = None,
                    formats: Sequence[str] = FORMATS) -> list[Path]:
    """Write ``<out_dir>/<name>.<format>`` for every garment; ``names[id]`` names garment ``id``
    (default ``garment-<id>``). Returns the written paths."""
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise InputError(f"unknown mesh format {unknown[0]!r}; use one of {', '.join(FORMATS)}")
    if not np.isfinite(positions).all():
        raise InputError("draped positions contain NaN; nothing exported")
    meshes = garment_meshes(positions, triangles, garment_id, np.asarray(layer))
    if names is not None and len(names) <= max(meshes):
        raise InputError(f"{len(names)} garment names given for garment ids up to {max(meshes)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for gid, mesh in meshes.items():
        name = names[gid] if names is not None else f"garment-{gid}"
        for fmt in formats:
            path = out / f"{name}.{fmt}"
            mesh.export(path, file_type=fmt)
            written.append(path)
    return written
