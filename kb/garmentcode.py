"""GarmentCode JSON specifications (and the older GPG format) read into ``kb.pattern.GarmentFile``.

Everything returned is in metres: file units (``properties.units_in_meter``) are converted. Relative
curvature control points stay relative. A file's garments are the connected components of its
stitch graph, named after the file stem unless its ``seamantic`` block names them.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import jsonschema
import numpy as np

from kb.errors import InputError
from kb.pattern import Anchor, Curvature, Edge, Garment, GarmentFile, Panel, Stitch
from kb.store import ontology_path

CONTROL_POINTS = {"quadratic": 1, "cubic": 2}
"""Relative control points per Bezier curvature type."""


def load_garment_file(path: str | Path) -> GarmentFile:
    """Read and check one garment file; every error is one ``InputError`` naming the file."""
    return parse_garment(read_json(path), path)


def read_json(path: str | Path) -> dict:
    """A JSON object from a file; unreadable files, bad JSON and keys named twice are InputErrors."""

    def unique(pairs: list) -> dict:
        obj = {}
        for key, value in pairs:
            if key in obj:
                raise InputError(f"{path}: duplicate name {key!r} (named twice in one JSON object)")
            obj[key] = value
        return obj

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"), object_pairs_hook=unique)
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: invalid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object at the top level")
    return data


@cache
def _validator() -> jsonschema.Draft202012Validator:
    schema = json.loads(ontology_path("seamantic.schema.json").read_text(encoding="utf-8"))
    return jsonschema.Draft202012Validator(schema)


def check_block(block: object, where: str) -> dict:
    """Validate a ``seamantic`` block against ``kb/ontology/seamantic.schema.json``."""
    error = jsonschema.exceptions.best_match(_validator().iter_errors(block))
    if error is None:
        return block
    at = "/".join(str(p) for p in error.absolute_path) or "top level"
    message = error.message
    if error.validator == "enum":
        field = str(error.absolute_path[-1]).replace("_", " ") if error.absolute_path else "value"
        message = f"unknown {field} {error.instance!r} (expected one of {', '.join(error.validator_value)})"
    raise InputError(f"{where}: seamantic block, {at}: {message}")


def units_in_meter(data: dict, path: str | Path) -> float:
    """File units per metre (100 for cm); missing, non-numeric or non-positive is a wrong unit."""
    props = data.get("properties")
    value = props.get("units_in_meter") if isinstance(props, dict) else None
    if not _is_number(value) or value <= 0:
        raise InputError(f"{path}: wrong unit: properties.units_in_meter must be a positive number, "
                         f"got {value!r}")
    return float(value)


def parse_anchor(spec: dict, units: float, where: str) -> Anchor:
    """An anchor from a schema-checked block entry; ``position`` in file units becomes metres."""
    up = np.asarray(spec["up"], dtype=float)
    norm = float(np.linalg.norm(up))
    if norm == 0.0:
        raise InputError(f"{where}: anchor up vector is zero")
    x, y = spec["position"]
    return Anchor(spec["feature_point"], (x / units, y / units), tuple(float(c) for c in up / norm),
                  spec["segment"])


def parse_garment(data: dict, path: str | Path) -> GarmentFile:
    """A ``GarmentFile`` from the parsed JSON of a garment file (see ``load_garment_file``); its
    panels are in ``panel_order`` (then file order)."""
    pattern = data.get("pattern")
    if not isinstance(pattern, dict):
        raise InputError(f"{path}: not a garment specification: no 'pattern' object")
    raw_panels = pattern.get("panels")
    if not isinstance(raw_panels, dict) or not raw_panels:
        raise InputError(f"{path}: no panels ('pattern.panels' must be a non-empty object)")
    units = units_in_meter(data, path)
    coords = data["properties"].get("curvature_coords", "relative")
    if coords != "relative":
        raise InputError(f"{path}: curvature_coords {coords!r} is not supported (only 'relative')")
    block = check_block(data.get("seamantic", {}), str(path))
    if "outfit" in block:
        raise InputError(f"{path}: a garment file cannot hold an outfit block")

    panels = {name: _panel(name, spec, units, f"{path}: panel {name!r}")
              for name, spec in raw_panels.items()}
    for name, spec in block.get("anchors", {}).items():
        if name not in panels:
            raise InputError(f"{path}: seamantic anchor for unknown panel {name!r}")
        panels[name].anchor = parse_anchor(spec, units, f"{path}: panel {name!r}")
    stitches = _stitches(pattern.get("stitches", []), panels, str(path))
    order = _panel_order(pattern.get("panel_order"), panels, str(path))
    stem = Path(path).stem.removesuffix("_specification")
    garments = _garments(_components(order, stitches), block, stem, str(path))
    return GarmentFile(str(path), stem, {n: panels[n] for n in order}, stitches, garments)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _vector(value: object, n: int, what: str) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n or not all(_is_number(v) for v in value):
        raise InputError(f"{what} must be {n} numbers, got {json.dumps(value)[:60]}")
    return tuple(float(v) for v in value)


def _panel(name: str, spec: object, units: float, at: str) -> Panel:
    if not isinstance(spec, dict):
        raise InputError(f"{at}: a panel must be an object")
    raw = spec.get("vertices")
    if not isinstance(raw, list) or len(raw) < 3:
        count = len(raw) if isinstance(raw, list) else 0
        raise InputError(f"{at}: {count} vertices, a panel needs at least 3")
    vertices = np.array([_vector(v, 2, f"{at}: vertex {i}") for i, v in enumerate(raw)]) / units
    raw_edges = spec.get("edges")
    if not isinstance(raw_edges, list) or not raw_edges:
        raise InputError(f"{at}: no edges")
    edges = [_edge(e, len(vertices), units, f"{at}, edge {i}") for i, e in enumerate(raw_edges)]
    _check_loop(edges, len(vertices), at)
    label = spec.get("label")
    if label is not None and not isinstance(label, str):
        raise InputError(f"{at}: label must be a string")
    return Panel(name, vertices, edges,
                 np.array(_vector(spec.get("translation", [0, 0, 0]), 3, f"{at}: translation")) / units,
                 np.array(_vector(spec.get("rotation", [0, 0, 0]), 3, f"{at}: rotation")), label)


def _edge(spec: object, n_vertices: int, units: float, at: str) -> Edge:
    ends = spec.get("endpoints") if isinstance(spec, dict) else None
    if not (isinstance(ends, list) and len(ends) == 2
            and all(isinstance(v, int) and not isinstance(v, bool) for v in ends)):
        raise InputError(f"{at}: endpoints must be two vertex indices, got {json.dumps(ends)}")
    for v in ends:
        if not 0 <= v < n_vertices:
            raise InputError(f"{at}: endpoint {v} out of range ({n_vertices} vertices)")
    label = spec.get("label")
    if label is not None and not isinstance(label, str):
        raise InputError(f"{at}: label must be a string")
    return Edge(ends[0], ends[1], _curvature(spec.get("curvature"), units, at), label)


def _curvature(spec: object, units: float, at: str) -> Curvature:
    """GarmentCode's ``{"type", "params"}``, or GPG's plain ``[x, y]`` quadratic control point."""
    if spec is None:
        return Curvature()
    if isinstance(spec, list):
        return Curvature("quadratic", (_vector(spec, 2, f"{at}: curvature"),))
    kind = spec.get("type") if isinstance(spec, dict) else None
    params = spec.get("params") if isinstance(spec, dict) else None
    if kind in CONTROL_POINTS:
        n = CONTROL_POINTS[kind]
        if not isinstance(params, list) or len(params) != n:
            raise InputError(f"{at}: {kind} curvature needs {n} control point(s), got "
                             f"{json.dumps(params)[:60]}")
        return Curvature(kind, tuple(_vector(p, 2, f"{at}: curvature control point") for p in params))
    if kind == "circle":
        if not (isinstance(params, list) and len(params) == 3 and _is_number(params[0])
                and params[0] > 0 and all(f in (0, 1) for f in params[1:])):
            raise InputError(f"{at}: circle curvature params must be [radius > 0, large_arc 0|1, "
                             f"right 0|1], got {json.dumps(params)[:60]}")
        return Curvature("circle", (params[0] / units, bool(params[1]), bool(params[2])))
    raise InputError(f"{at}: unknown curvature type {json.dumps(kind)} "
                     f"(expected quadratic, cubic or circle)")


def _check_loop(edges: list[Edge], n_vertices: int, at: str) -> None:
    """The edges, in file order, must form one closed loop through every vertex once."""
    for i, edge in enumerate(edges):
        j = (i + 1) % len(edges)
        if edge.end != edges[j].start:
            raise InputError(f"{at}: open outline: edge {i} ends at vertex {edge.end} but edge {j} "
                             f"starts at vertex {edges[j].start}")
    if sorted(e.start for e in edges) != list(range(n_vertices)):
        raise InputError(f"{at}: the outline does not pass once through each of the "
                         f"{n_vertices} vertices")


def _stitches(raw: object, panels: dict[str, Panel], where: str) -> list[Stitch]:
    if not isinstance(raw, list):
        raise InputError(f"{where}: 'pattern.stitches' must be a list")
    stitches, sewn = [], {}
    for k, spec in enumerate(raw):
        at = f"{where}: stitch {k}"
        if not isinstance(spec, list) or len(spec) not in (2, 3):
            count = len(spec) if isinstance(spec, list) else 0
            raise InputError(f"{at}: a stitch has 2 sides ([{{panel, edge}}, {{panel, edge}}] and "
                             f"optionally \"right_wrong\"), this one has {count}")
        if len(spec) == 3 and spec[2] != "right_wrong":
            raise InputError(f"{at}: has 3 sides; a third element may only be \"right_wrong\"")
        a, b = (_side(side, panels, at) for side in spec[:2])
        if a == b:
            raise InputError(f"{at}: sews panel {a[0]!r}, edge {a[1]} to itself")
        for side in (a, b):
            if side in sewn:
                raise InputError(f"{at}: panel {side[0]!r}, edge {side[1]} is already sewn in "
                                 f"stitch {sewn[side]}")
            sewn[side] = k
        stitches.append(Stitch(a, b, len(spec) == 3))
    return stitches


def _side(spec: object, panels: dict[str, Panel], at: str) -> tuple[str, int]:
    panel = spec.get("panel") if isinstance(spec, dict) else None
    edge = spec.get("edge") if isinstance(spec, dict) else None
    if not isinstance(panel, str) or not isinstance(edge, int) or isinstance(edge, bool):
        raise InputError(f"{at}: a side must be {{\"panel\": name, \"edge\": index}}, got "
                         f"{json.dumps(spec)[:60]}")
    if panel not in panels:
        raise InputError(f"{at}: no panel {panel!r}")
    if not 0 <= edge < len(panels[panel].edges):
        raise InputError(f"{at}: panel {panel!r} has no edge {edge} "
                         f"({len(panels[panel].edges)} edges)")
    return panel, edge


def _panel_order(raw: object, panels: dict[str, Panel], where: str) -> list[str]:
    """``pattern.panel_order`` (optional), completed by the remaining panels in file order."""
    if raw is None:
        return list(panels)
    if not isinstance(raw, list):
        raise InputError(f"{where}: 'pattern.panel_order' must be a list of panel names")
    for name in raw:
        if name not in panels:
            raise InputError(f"{where}: panel_order names unknown panel {name!r}")
    if len(set(raw)) != len(raw):
        raise InputError(f"{where}: panel_order names a panel twice")
    return raw + [n for n in panels if n not in set(raw)]


def _components(order: list[str], stitches: list[Stitch]) -> list[list[str]]:
    """Connected components of the stitch graph, each in panel order, ordered by first panel."""
    neighbours = {n: set() for n in order}
    for s in stitches:
        neighbours[s.a[0]].add(s.b[0])
        neighbours[s.b[0]].add(s.a[0])
    rank = {n: i for i, n in enumerate(order)}
    seen, components = set(), []
    for start in order:
        if start in seen:
            continue
        seen.add(start)
        todo, component = [start], []
        while todo:
            n = todo.pop()
            component.append(n)
            todo.extend(m for m in neighbours[n] - seen)
            seen |= neighbours[n]
        components.append(sorted(component, key=rank.__getitem__))
    return components


def _garments(components: list[list[str]], block: dict, stem: str, where: str) -> list[Garment]:
    names = [stem] if len(components) == 1 else [f"{stem}-{k + 1}" for k in range(len(components))]
    garments = [Garment(name, panels) for name, panels in zip(names, components, strict=True)]
    named = {}
    if "garment" in block:
        if len(components) != 1:
            raise InputError(f"{where}: seamantic 'garment' names one garment but the file has "
                             f"{len(components)}; use 'garments' keyed by a panel of each")
        named = {components[0][0]: block["garment"]}
    named.update(block.get("garments", {}))
    claimed = {}
    for panel, spec in named.items():
        k = next((k for k, c in enumerate(components) if panel in c), None)
        if k is None:
            raise InputError(f"{where}: seamantic garments: no panel {panel!r}")
        if k in claimed:
            raise InputError(f"{where}: seamantic garments: {claimed[k]!r} and {panel!r} are "
                             f"panels of the same garment")
        claimed[k] = panel
        garments[k].name = spec.get("name", garments[k].name)
        garments[k].type = spec.get("type")
    if len({g.name for g in garments}) != len(garments):
        raise InputError(f"{where}: two garments are named the same")
    return garments
