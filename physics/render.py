"""Pictures without a GPU or display: an orthographic numpy z-buffer rasteriser with Lambert shading.

Triangles are rasterised in vectorised batches: every triangle's pixel bounding box is expanded into
candidate pixels, tested with barycentric coordinates, and the nearest candidate per pixel wins.
Coordinates are metres (y up, +z front); colours are RGB 0-255. PNGs are written with Pillow.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from PIL import Image, ImageDraw

HULL_COLOURS: dict[str, tuple[int, int, int]] = {
    "neck": (240, 190, 70),
    "leftArm": (67, 147, 195),
    "rightArm": (150, 110, 190),
    "torso": (214, 96, 77),
    "leftLeg": (90, 170, 90),
    "rightLeg": (40, 120, 110),
    "bothLegs": (200, 120, 170),
    "torsoAndLegs": (230, 140, 60),
}
"""A colour per body segment hull, for patterns drawn by the hull they lie on."""

BODY_COLOUR = (205, 205, 205)
BACKGROUND = (255, 255, 255)
AMBIENT = 0.35
"""Share of the light that reaches every face; the rest follows Lambert's cosine."""

BATCH_PIXELS = 3_000_000
"""Candidate pixels rasterised at once (bounds the memory of one batch)."""

VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "front": ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
    "side": ((0.0, 0.0, -1.0), (-1.0, 0.0, 0.0)),
    "back": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
}
"""Each view's image-right and viewing directions: from the front, from the body's left, from behind."""

Mesh = tuple[np.ndarray, np.ndarray, np.ndarray]
"""Vertices (n, 3) in metres, faces (m, 3), and an RGB colour (3,) or one per vertex (n, 3)."""


def render_views(meshes: Sequence[Mesh], path: str | Path, views: Sequence[str] = ("front", "side", "back"),
                 size: tuple[int, int] = (1200, 800), title: str | None = None) -> Path:
    """One PNG (``size`` = width, height in pixels) with the meshes seen orthographically from each
    of ``views`` (keys of ``VIEWS``), side by side at one common scale."""
    unknown = [v for v in views if v not in VIEWS]
    if unknown:
        raise ValueError(f"unknown view {unknown[0]!r} (one of {', '.join(VIEWS)})")
    points, triangles, colours = _merge(meshes)
    width, height = size
    header = 28 if title else 0
    panel = (width // len(views), height - header - 20)
    right = {v: np.array(VIEWS[v][0]) for v in views}
    extent = max(np.ptp(points @ r) for r in right.values())
    scale = 0.92 * min(panel[0] / max(extent, 1e-9), panel[1] / max(np.ptp(points[:, 1]), 1e-9))
    image = Image.new("RGB", size, BACKGROUND)
    draw = ImageDraw.Draw(image)
    for k, view in enumerate(views):
        pixels = _rasterise(points, triangles, colours, view, panel, scale)
        image.paste(Image.fromarray(pixels), (k * panel[0], header))
        draw.text((k * panel[0] + panel[0] // 2, height - 12), view, fill=(60, 60, 60), anchor="mm")
    if title:
        draw.text((width // 2, header // 2), title, fill=(0, 0, 0), anchor="mm")
    path = Path(path)
    image.save(path)
    return path


def contact_sheet(images: Sequence[tuple[str, str | Path]], path: str | Path, columns: int = 3) -> Path:
    """Tile PNGs (``(title, path)`` each) in a grid of ``columns``, each captioned with its title."""
    tiles = [Image.open(p).convert("RGB") for _, p in images]
    cell_w, cell_h = max(t.width for t in tiles), max(t.height for t in tiles)
    caption = 30
    rows = -(-len(tiles) // columns)
    sheet = Image.new("RGB", (columns * cell_w, rows * (cell_h + caption)), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    for k, ((title, _), tile) in enumerate(zip(images, tiles)):
        x, y = (k % columns) * cell_w, (k // columns) * (cell_h + caption)
        draw.text((x + cell_w // 2, y + caption // 2), title, fill=(0, 0, 0), anchor="mm")
        sheet.paste(tile, (x, y + caption))
    path = Path(path)
    sheet.save(path)
    return path


def _merge(meshes: Sequence[Mesh]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All meshes as one: points (n, 3), triangles (m, 3), face colours (m, 3) in 0-255."""
    points, triangles, colours, start = [], [], [], 0
    for vertices, faces, rgb in meshes:
        vertices, faces = np.asarray(vertices, np.float64), np.asarray(faces, np.int64)
        rgb = np.asarray(rgb, np.float64)
        face_rgb = rgb[faces].mean(axis=1) if rgb.ndim == 2 else np.broadcast_to(rgb, (len(faces), 3))
        points.append(vertices)
        triangles.append(faces + start)
        colours.append(face_rgb)
        start += len(vertices)
    return np.concatenate(points), np.concatenate(triangles), np.concatenate(colours)


def _rasterise(points: np.ndarray, triangles: np.ndarray, colours: np.ndarray, view: str,
               panel: tuple[int, int], scale: float) -> np.ndarray:
    """The (h, w, 3) uint8 picture of one view: pixels of ``scale`` px per metre, centred."""
    right, forward = (np.array(v) for v in VIEWS[view])
    w, h = panel
    x = points @ right
    y = points[:, 1]
    sx = (x - (x.min() + x.max()) / 2) * scale + w / 2
    sy = h / 2 - (y - (y.min() + y.max()) / 2) * scale
    depth = points @ forward
    a, b, c = (triangles[:, k] for k in range(3))
    normal = np.cross(points[b] - points[a], points[c] - points[a])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-20)
    light = -forward + 0.4 * np.array([0.0, 1.0, 0.0]) - 0.3 * right
    shade = AMBIENT + (1 - AMBIENT) * np.abs(normal @ (light / np.linalg.norm(light)))
    face_rgb = np.clip(colours * shade[:, None], 0, 255)

    tx, ty = sx[triangles], sy[triangles]
    x0 = np.clip(np.floor(tx.min(1)).astype(np.int64), 0, w - 1)
    x1 = np.clip(np.ceil(tx.max(1)).astype(np.int64), 0, w - 1)
    y0 = np.clip(np.floor(ty.min(1)).astype(np.int64), 0, h - 1)
    y1 = np.clip(np.ceil(ty.max(1)).astype(np.int64), 0, h - 1)
    area = (tx[:, 1] - tx[:, 0]) * (ty[:, 2] - ty[:, 0]) - (tx[:, 2] - tx[:, 0]) * (ty[:, 1] - ty[:, 0])
    keep = np.nonzero(np.abs(area) > 1e-12)[0]
    counts = (x1 - x0 + 1)[keep] * (y1 - y0 + 1)[keep]
    zbuffer = np.full(w * h, np.inf)
    winner = np.full(w * h, -1, np.int64)
    ends = np.cumsum(counts)
    first = 0
    while first < len(keep):
        last = max(first + 1, int(np.searchsorted(ends, ends[first] - counts[first] + BATCH_PIXELS)))
        batch, n = keep[first:last], counts[first:last]
        tri = np.repeat(batch, n)
        k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        bw = x1[tri] - x0[tri] + 1
        px, py = x0[tri] + k % bw, y0[tri] + k // bw
        cx, cy = px + 0.5, py + 0.5
        bary = []
        for i, j in ((1, 2), (2, 0), (0, 1)):  # the weight of the vertex opposite edge (i, j)
            bary.append(((tx[tri, j] - tx[tri, i]) * (cy - ty[tri, i])
                         - (ty[tri, j] - ty[tri, i]) * (cx - tx[tri, i])) / area[tri])
        l0, l1, l2 = bary
        inside = (l0 >= -1e-9) & (l1 >= -1e-9) & (l2 >= -1e-9)
        tri, pixel = tri[inside], (py * w + px)[inside]
        z = (l0[inside] * depth[triangles[tri, 0]] + l1[inside] * depth[triangles[tri, 1]]
             + l2[inside] * depth[triangles[tri, 2]])
        order = np.argsort(z, kind="stable")
        pixel, nearest = np.unique(pixel[order], return_index=True)
        z, tri = z[order][nearest], tri[order][nearest]
        closer = z < zbuffer[pixel]
        zbuffer[pixel[closer]] = z[closer]
        winner[pixel[closer]] = tri[closer]
        first = last
    image = np.tile(np.array(BACKGROUND, np.uint8), (w * h, 1))
    hit = winner >= 0
    image[hit] = face_rgb[winner[hit]].astype(np.uint8)
    return image.reshape(h, w, 3)
