"""A body: a watertight triangle mesh, its parts (segments) and the paper's 11 feature points."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

from kb.errors import InputError
from physics.feature_points import PARTS, detect_feature_points, head_vertices, landmark_heights

SEGMENTATION_FILE = "ggg_body_segmentation.json"


@dataclass
class Body:
    """A body in metres (y up, +z front, the body's left at +x, feet at y = 0).

    ``segments`` maps each of ``PARTS`` to vertex ids, plus ``head``: the vertices above the chin
    (face and skull, which the neck hull leaves out). ``feature_points`` maps each of
    ``FEATURE_POINTS`` to a (3,) point on the surface (a mesh vertex).
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    segments: dict[str, np.ndarray]
    feature_points: dict[str, np.ndarray]

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        return trimesh.Trimesh(self.vertices, self.faces, process=False)

    @cached_property
    def heights(self) -> dict[str, float]:
        """The landmark heights (m): ``physics.feature_points.landmark_heights``."""
        return landmark_heights(self.vertices, self.faces, self.segments, self.name)


def _read_segmentation(path: Path, vertex_count: int) -> dict[str, np.ndarray]:
    try:
        raw = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: cannot read the segmentation: {e}") from e
    missing = [p for p in PARTS if p not in raw]
    if missing:
        raise InputError(f"{path}: segmentation lacks the parts {', '.join(missing)}")
    segments = {k: np.asarray(v, dtype=np.int64) for k, v in raw.items()}
    for k, ids in segments.items():
        if ids.size and (ids.min() < 0 or ids.max() >= vertex_count):
            raise InputError(f"{path}: part '{k}' has vertex ids outside 0..{vertex_count - 1}")
    return segments


def load_body(obj_path: str | Path, segmentation_path: str | Path | None = None,
              name: str | None = None) -> Body:
    """Read an A-pose body mesh (metres) and a GarmentCode segmentation, and detect its feature points.

    Without ``segmentation_path`` the file ``ggg_body_segmentation.json`` beside the mesh is used.
    """
    obj_path = Path(obj_path)
    try:
        mesh = trimesh.load(obj_path, process=False, force="mesh")
    except (OSError, ValueError) as e:
        raise InputError(f"{obj_path}: cannot read the body mesh: {e}") from e
    if len(mesh.faces) == 0:
        raise InputError(f"{obj_path}: the body mesh has no faces")
    segmentation_path = Path(segmentation_path or obj_path.with_name(SEGMENTATION_FILE))
    if not segmentation_path.is_file():
        raise InputError(f"{obj_path}: no body segmentation (looked for {segmentation_path})")
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    raw = _read_segmentation(segmentation_path, len(vertices))
    segments = {p: raw[p] for p in PARTS}
    segments["head"] = head_vertices(vertices, raw)
    heights = landmark_heights(vertices, faces, segments, str(obj_path))
    body = Body(name or obj_path.stem, vertices, faces, segments, detect_feature_points(vertices, segments, heights))
    body.__dict__["heights"] = heights  # measured once: seeds the cached property
    return body


def body_from_spec(spec: str, segmentation_path: str | Path | None = None) -> Body:
    """A body from ``mannequin:<preset>`` (S, M, XL, mean, mean_apart) or a path to an .obj file."""
    if spec.startswith("mannequin:"):
        from physics.mannequin import mannequin  # mannequin builds on Body: import at call time

        return mannequin(spec.split(":", 1)[1])
    path = Path(spec)
    if path.suffix.lower() != ".obj" or not path.is_file():
        raise InputError(f"{spec}: not a body (use mannequin:S|M|XL|mean|mean_apart or an .obj file)")
    return load_body(path, segmentation_path)
