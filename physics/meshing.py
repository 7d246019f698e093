"""Pattern meshing: each panel's outline resampled by arc length and triangulated with quality,
seams given matching boundary samples on both sides.

Lengths are in metres; ``edge_length`` is the target triangle side ``h``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import triangle

from kb.errors import InputError
from kb.pattern import Edge, GarmentFile, Panel, Stitch

_DENSE = 16  # parameter samples per output segment when measuring arc length


@dataclass
class PanelMesh:
    """A triangulated panel: ``vertices2d`` (n, 2) metres in the panel frame, ``faces`` (m, 3)
    counter-clockwise in that frame, and ``edge_vertices[i]``: the boundary vertex ids along
    outline edge ``i``, start to end."""

    vertices2d: np.ndarray
    faces: np.ndarray
    edge_vertices: dict[int, np.ndarray]


@dataclass
class GarmentMesh:
    """All panels of a garment file meshed together.

    ``vertices2d``/``faces`` merge the panel meshes (panel order of ``panels``; ``offsets[name]`` is a
    panel's first global vertex id), ``panel_of_vertex`` names each vertex's panel, and
    ``seam_pairs`` (k, 2) holds the global vertex ids that a seam sews together.
    """

    panels: dict[str, PanelMesh]
    offsets: dict[str, int]
    vertices2d: np.ndarray
    faces: np.ndarray
    panel_of_vertex: np.ndarray
    seam_pairs: np.ndarray


def resample_edge(edge: Edge, vertices: np.ndarray, segments: int) -> np.ndarray:
    """``segments + 1`` points along ``edge``, evenly spaced in arc length (metres)."""
    dense = edge.points(vertices, segments * _DENSE)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    target = np.linspace(0.0, s[-1], segments + 1)
    return np.column_stack([np.interp(target, s, dense[:, 0]), np.interp(target, s, dense[:, 1])])


def edge_segments(panel: Panel, edge_length: float) -> list[int]:
    """Default number of boundary segments per outline edge: about one per ``edge_length``."""
    return [max(1, int(np.ceil(e.length(panel.vertices) / edge_length - 1e-9))) for e in panel.edges]


def mesh_panel(panel: Panel, edge_length: float = 0.01,
               segments: dict[int, int] | None = None) -> PanelMesh:
    """Triangulate ``panel`` with triangles of side about ``edge_length`` metres.

    ``segments`` overrides the number of boundary segments of some edges (seams use it). Boundary
    samples are kept exactly (no Steiner points on the outline); the interior gets a quality mesh
    (minimum angle 30°, maximum area √3/4·h²).
    """
    counts = edge_segments(panel, edge_length)
    for i, n in (segments or {}).items():
        counts[i] = n
    boundary, edge_vertices = [], {}
    for i, (edge, n) in enumerate(zip(panel.edges, counts)):
        pts = resample_edge(edge, panel.vertices, n)[:-1]
        start = sum(len(b) for b in boundary)
        edge_vertices[i] = np.arange(start, start + n + 1)
        boundary.append(pts)
    boundary = np.concatenate(boundary)
    nb = len(boundary)
    for ids in edge_vertices.values():
        ids[-1] %= nb  # the last edge ends where the first one starts
    seg = np.column_stack([np.arange(nb), (np.arange(nb) + 1) % nb])
    gaps = np.linalg.norm(boundary[seg[:, 1]] - boundary[seg[:, 0]], axis=1)
    if gaps.min() < 1e-6:
        raise InputError(f"panel '{panel.name}': outline has a zero-length edge or repeated vertex")
    area = np.sqrt(3.0) / 4.0 * edge_length**2
    result = triangle.triangulate({"vertices": boundary, "segments": seg}, f"pq30a{area:.12f}YQ")
    vertices, faces = result["vertices"], result["triangles"]
    if not np.allclose(vertices[:nb], boundary):
        raise InputError(f"panel '{panel.name}': outline intersects itself")
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    faces = np.where((cross < 0)[:, None], faces[:, ::-1], faces)
    return PanelMesh(vertices, faces.astype(np.int64), edge_vertices)


def seam_orientation_reversed(stitch: Stitch) -> bool:
    """GarmentCode sews edge ``a`` forward to edge ``b`` backward, unless the stitch is right-wrong."""
    return not stitch.right_wrong


def mesh_garment(gf: GarmentFile, edge_length: float = 0.01) -> GarmentMesh:
    """Mesh every panel of ``gf``; both sides of each stitch get the same number of samples (that of
    the longer side), paired by normalised arc length."""
    counts = {name: edge_segments(p, edge_length) for name, p in gf.panels.items()}
    for st in gf.stitches:
        for side in (st.a, st.b):
            if side[0] not in gf.panels or not 0 <= side[1] < len(gf.panels[side[0]].edges):
                raise InputError(f"{gf.path}: stitch refers to missing edge {side[1]} of panel '{side[0]}'")
    changed = True
    while changed:  # an edge sewn twice takes the largest count of all its partners
        changed = False
        for st in gf.stitches:
            n = max(counts[st.a[0]][st.a[1]], counts[st.b[0]][st.b[1]])
            for p, e in (st.a, st.b):
                if counts[p][e] != n:
                    counts[p][e], changed = n, True
    panels, offsets, start = {}, {}, 0
    for name, panel in gf.panels.items():
        panels[name] = mesh_panel(panel, edge_length, dict(enumerate(counts[name])))
        offsets[name] = start
        start += len(panels[name].vertices2d)
    pairs = []
    for st in gf.stitches:
        ia = panels[st.a[0]].edge_vertices[st.a[1]] + offsets[st.a[0]]
        ib = panels[st.b[0]].edge_vertices[st.b[1]] + offsets[st.b[0]]
        pairs.append(np.column_stack([ia, ib[::-1] if seam_orientation_reversed(st) else ib]))
    names = list(panels)
    return GarmentMesh(
        panels=panels,
        offsets=offsets,
        vertices2d=np.concatenate([panels[n].vertices2d for n in names]),
        faces=np.concatenate([panels[n].faces + offsets[n] for n in names]),
        panel_of_vertex=np.concatenate([[n] * len(panels[n].vertices2d) for n in names]),
        seam_pairs=np.concatenate(pairs) if pairs else np.zeros((0, 2), np.int64),
    )
