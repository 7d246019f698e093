"""``seamantic place OUTFIT --out DIR``: pre-position an outfit's garments and write meshes and a picture."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import trimesh

from physics.body import body_from_spec
from physics.hull import segment_hulls
from physics.placement import PlacedGarment, place_outfit
from physics.render import BODY_COLOUR, HULL_COLOURS, render_views
from seamantic.pipeline import DRESS_BODY, load_outfit, outfit_layers, with_anchors

HELP = "pre-position an outfit's garments on a body; write OBJ/GLB meshes and a picture"



def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("outfit", metavar="OUTFIT",
                        help="library outfit or garment name (fig4, shirt, ...), or an outfit or garment file")
    parser.add_argument("--body", help="mannequin:S|M|XL|mean|mean_apart or an .obj file "
                                       "(default: the outfit's body, else mannequin:M)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    report = place(args.outfit, args.out, args.body)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    rows = [(g["garment"], p["pattern"], p["hull"], p["layer"]) for g in report["garments"] for p in g["patterns"]]
    widths = [max(len(str(r[k])) for r in rows + [("garment", "pattern", "hull", "layer")]) for k in range(4)]
    print(f"body: {report['body']}")
    for row in [("garment", "pattern", "hull", "layer")] + rows:
        print("  ".join(f"{str(v):<{w}}" for v, w in zip(row, widths)).rstrip())
    print(f"wrote {len(report['files'])} files to {args.out}")
    return 0


def place(source: str, out: str | Path, body: str | None = None,
          layers: dict[tuple[str, str], int] | None = None) -> dict:
    """Pre-position ``source`` (see ``seamantic.pipeline.load_outfit``) on ``body`` and write
    ``out/<garment>.obj``, ``.glb`` and ``out/placement.png``. ``layers`` ((garment, panel) -> layer)
    default to the reasoner's pattern layers. Returns the report that ``--json`` prints."""
    outfit = load_outfit(source)
    spec = body or outfit.body or DRESS_BODY
    person = body_from_spec(spec)
    garments = {name: with_anchors(gf) for name, gf in outfit.garments.items()}
    layers = outfit_layers(outfit) if layers is None else layers
    placed = place_outfit(garments, person, segment_hulls(person), layers)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files, report = [], []
    for name, gf in garments.items():
        for garment in gf.garments:
            mesh = _garment_mesh(placed[name], garment.panels)
            for suffix in ("obj", "glb"):
                path = out / f"{garment.name}.{suffix}"
                mesh.export(path, file_type=suffix)
                files.append(str(path))
            report.append({"garment": garment.name, "patterns": [
                {"pattern": p, "hull": placed[name].hull[p], "layer": placed[name].layer[p]}
                for p in garment.panels]})
    picture = [(person.vertices, person.faces, np.array(BODY_COLOUR))]
    picture += [(pg.positions, pg.mesh.faces, _colours(pg)) for pg in placed.values()]
    files.append(str(render_views(picture, out / "placement.png", title=f"{source} on {spec}")))
    return {"body": spec, "garments": report, "files": files}


def _colours(pg: PlacedGarment) -> np.ndarray:
    """RGB (n, 3) per vertex by the hull its pattern lies on."""
    return np.array([HULL_COLOURS[pg.hull[p]] for p in pg.mesh.panel_of_vertex], dtype=np.uint8)


def _garment_mesh(pg: PlacedGarment, panels: list[str]) -> trimesh.Trimesh:
    """The placed mesh of some panels, coloured by hull."""
    keep = np.isin(pg.mesh.panel_of_vertex, panels)
    faces = pg.mesh.faces[keep[pg.mesh.faces].all(axis=1)]
    colours = np.column_stack([_colours(pg), np.full(len(keep), 255, np.uint8)])
    mesh = trimesh.Trimesh(pg.positions, faces, vertex_colors=colours, process=False)
    mesh.remove_unreferenced_vertices()
    return mesh
