"""Import of the shared GarmentCode/GPG data, seamantic blocks, outfits and the import/info commands."""

import json
import os
import subprocess
import sys
from pathlib import Path

import networkx as nx
import pytest

from kb.errors import InputError
from kb.garmentcode import load_garment_file
from kb.importer import import_paths
from kb.library import library_garments, library_outfits, resolve_outfit
from kb.namespaces import Graphs, g, instance
from kb.outfit import OrderOverride, load_outfit_file
from kb.store import GarmentStore

FOLDERS = ("garmentcode", "gpg", "garmentcode-samples")


def spec_files(shared_data: Path) -> list[Path]:
    """Every garment specification in the shared data, found independently of the importer."""
    return sorted([*(shared_data / "garmentcode").glob("*_specification.json"),
                   *(shared_data / "gpg").glob("*.json"),
                   *(shared_data / "garmentcode-samples").glob("*/*_specification.json")])


def raw_components(spec: dict) -> list[set[str]]:
    graph = nx.Graph()
    graph.add_nodes_from(spec["pattern"]["panels"])
    graph.add_edges_from((s[0]["panel"], s[1]["panel"]) for s in spec["pattern"]["stitches"])
    return [set(c) for c in nx.connected_components(graph)]


def rows(store: GarmentStore, sparql: str) -> list[tuple]:
    return [tuple(term.value for term in row) for row in store.query(sparql)]


@pytest.fixture(scope="module")
def imported(shared_data):
    store = GarmentStore(None)
    reports = import_paths(store, [shared_data / f for f in FOLDERS])
    return store, {Path(r.file).resolve(): r for r in reports}


def test_every_spec_is_imported_with_its_counts(shared_data, imported):
    store, reports = imported
    files = spec_files(shared_data)
    assert len(files) == 227 and set(reports) == {f.resolve() for f in files}
    per_file = {f: n for f, n in rows(store, """
        SELECT ?f (COUNT(DISTINCT ?p) AS ?n) WHERE { ?gar g:sourceFile ?f ; g:hasPart ?p } GROUP BY ?f""")}
    seams = {f: n for f, n in rows(store, """
        SELECT ?f (COUNT(DISTINCT ?s) AS ?n) WHERE {
            ?s a g:Seam ; g:seamSide ?e . ?p g:hasEdge ?e . ?gar g:hasPart ?p ; g:sourceFile ?f
        } GROUP BY ?f""")}
    garments = {f: n for f, n in rows(store, """
        SELECT ?f (COUNT(DISTINCT ?gar) AS ?n) WHERE { ?gar a g:Garment ; g:sourceFile ?f } GROUP BY ?f""")}
    for f in files:
        raw = json.loads(f.read_text())
        report = reports[f.resolve()]
        panels, stitches = len(raw["pattern"]["panels"]), len(raw["pattern"]["stitches"])
        components = len(raw_components(raw))
        assert (report.patterns, report.stitches, len(report.garments)) == (panels, stitches, components)
        stored = int(per_file[report.file]), int(seams.get(report.file, 0)), int(garments[report.file])
        assert stored == (panels, stitches, components)


def test_sewn_components_are_the_garments(imported):
    store, _ = imported
    sewn = nx.Graph()
    sewn.add_nodes_from(p for (p,) in rows(store, "SELECT ?p WHERE { ?p a g:ClothPattern }"))
    sewn.add_edges_from(rows(store, "SELECT ?a ?b WHERE { ?a g:isDirectlySewedWith ?b }"))
    parts: dict[str, set] = {}
    for gar, p in rows(store, "SELECT ?g ?p WHERE { ?g a g:Garment ; g:hasPart ?p }"):
        parts.setdefault(gar, set()).add(p)
    assert len(parts) == 227
    assert {frozenset(c) for c in nx.connected_components(sewn)} == {frozenset(s) for s in parts.values()}
    assert not store.query("ASK { ?a g:isDirectlySewedWith ?b "
                           "FILTER NOT EXISTS { ?b g:isDirectlySewedWith ?a } }")


@pytest.mark.parametrize("name", ["garmentcode/dress_pencil_specification.json",
                                  "garmentcode/hoody_mean_specification.json",
                                  "garmentcode/js_mean_all_specification.json",
                                  "garmentcode/shirt_mean_specification.json",
                                  "gpg/skirt_2_panels.json"])
def test_one_garment_per_reference_file(shared_data, name):
    gf = load_garment_file(shared_data / name)
    stem = Path(name).stem.removesuffix("_specification")
    assert [x.name for x in gf.garments] == [stem]
    assert gf.garments[0].panels and set(gf.garments[0].panels) == set(gf.panels)


def test_units_become_metres(shared_data, imported):
    """Straight edge lengths in the store equal the raw file distance divided by units_in_meter."""
    store, _ = imported
    for name, units in (("gpg/jacket.json", 300), ("garmentcode/shirt_mean_specification.json", 100)):
        raw = json.loads((shared_data / name).read_text())
        assert raw["properties"]["units_in_meter"] == units
        gf = load_garment_file(shared_data / name)
        panel_name, panel = next(iter(raw["pattern"]["panels"].items()))
        i, edge = next((i, e) for i, e in enumerate(panel["edges"]) if "curvature" not in e)
        (ax, ay), (bx, by) = (panel["vertices"][v] for v in edge["endpoints"])
        expected = ((ax - bx) ** 2 + (ay - by) ** 2) ** 0.5 / units
        garment = next(x.name for x in gf.garments if panel_name in x.panels)
        node = instance(gf.source, garment, panel_name, "edge", str(i))
        (length,) = rows(store, f"SELECT ?l WHERE {{ {node} g:length ?l }}")[0]
        assert float(length) == pytest.approx(expected, rel=1e-9)
        assert gf.panels[panel_name].translation == pytest.approx(
            [t / units for t in panel["translation"]])


def test_curvature_formats(shared_data):
    gpg = load_garment_file(shared_data / "gpg/skirt_2_panels.json")
    front = gpg.panels["front"].edges[0]
    assert (front.curvature.kind, front.curvature.params) == ("quadratic", ((0.5, -0.1),))
    for f in sorted((shared_data / "garmentcode-samples").glob("*/*_specification.json")):
        raw = json.loads(f.read_text())
        hit = next(((n, i, e["curvature"]["params"]) for n, p in raw["pattern"]["panels"].items()
                    for i, e in enumerate(p["edges"])
                    if e.get("curvature", {}).get("type") == "circle"), None)
        if hit:
            break
    name, i, (radius, large, right) = hit
    curvature = load_garment_file(f).panels[name].edges[i].curvature
    assert curvature.kind == "circle"
    assert curvature.params == pytest.approx((radius / 100, bool(large), bool(right)))


def write(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data))
    return path


def test_seamantic_block_names_types_and_anchors(shared_data, tmp_path):
    raw = json.loads((shared_data / "garmentcode/shirt_mean_specification.json").read_text())
    raw["seamantic"] = {"garment": {"name": "my_shirt", "type": "Shirt"},
                        "anchors": {"left_ftorso": {"feature_point": "leftNipple", "position": [10, 20],
                                                    "up": [0, 2], "segment": "torso"}}}
    path = write(tmp_path / "shirt_block.json", raw)
    store = GarmentStore(None)
    (report,) = import_paths(store, [path])
    assert report.garments == ["my_shirt"]
    garment = instance("shirt_block", "my_shirt")
    pattern = instance("shirt_block", "my_shirt", "left_ftorso")
    assert store.query(f"ASK {{ GRAPH {Graphs.ASSERTED} {{ {garment} a g:Shirt ; g:hasPart {pattern} . "
                       f"{pattern} g:isPartOf {garment} }} }}")
    u, v, up_u, up_v, fp, seg = rows(store, f"""SELECT ?u ?v ?uu ?uv ?fp ?seg WHERE {{
        {pattern} g:hasAnchor ?a . ?a g:anchorU ?u ; g:anchorV ?v ; g:upU ?uu ; g:upV ?uv ;
        g:anchorFeaturePoint ?fp ; g:anchorSegment ?seg . ?fp g:liesOn {pattern} }}""")[0]
    assert (float(u), float(v), float(up_u), float(up_v)) == pytest.approx((0.1, 0.2, 0.0, 1.0))
    assert (fp, seg) == (g("leftNipple").value, g("torso").value)


def two_garment_file(shared_data: Path) -> dict:
    """dress_pencil and shirt_mean in one file (panels prefixed), shirt panels first in panel_order."""
    merged = None
    for prefix, name in (("d_", "dress_pencil"), ("s_", "shirt_mean")):
        raw = json.loads((shared_data / f"garmentcode/{name}_specification.json").read_text())
        pattern = raw["pattern"]
        pattern["panels"] = {prefix + n: p for n, p in pattern["panels"].items()}
        pattern["stitches"] = [[{"panel": prefix + s["panel"], "edge": s["edge"]} for s in st[:2]] + st[2:]
                               for st in pattern["stitches"]]
        pattern["panel_order"] = [prefix + n for n in pattern["panel_order"]]
        if merged is None:
            merged = raw
        else:
            merged["pattern"]["panels"].update(pattern["panels"])
            merged["pattern"]["stitches"] += pattern["stitches"]
            merged["pattern"]["panel_order"] = pattern["panel_order"] + merged["pattern"]["panel_order"]
    return merged


def test_several_components_are_several_garments(shared_data, tmp_path):
    raw = two_garment_file(shared_data)
    gf = load_garment_file(write(tmp_path / "combo_specification.json", raw))
    assert [x.name for x in gf.garments] == ["combo-1", "combo-2"]
    assert all(p.startswith("s_") for p in gf.garments[0].panels)
    assert len(gf.garments[1].panels) == 6
    raw["seamantic"] = {"garments": {"s_right_sleeve_b": {"name": "shirt", "type": "Shirt"},
                                     raw["pattern"]["panel_order"][-1]: {"name": "dress"}}}
    gf = load_garment_file(write(tmp_path / "combo_specification.json", raw))
    assert [(x.name, x.type) for x in gf.garments] == [("shirt", "Shirt"), ("dress", None)]


def outfit_file(tmp_path: Path, shared_data: Path, name: str, order: list) -> Path:
    rel = lambda p: os.path.relpath(shared_data / p, tmp_path)  # noqa: E731
    return write(tmp_path / f"{name}.json", {"seamantic": {"outfit": {
        "name": name, "body": "mannequin:M",
        "garments": {"skirt": rel("gpg/skirt_2_panels.json"),
                     "shirt": rel("garmentcode/shirt_mean_specification.json")},
        "dressed_after": [order],
        "overrides": [{"pattern": "skirt/front", "dressed_after": "shirt"},
                      {"pattern": "shirt/left_ftorso", "dressed_before": "skirt/back"}],
        "anchors": {"shirt/left_ftorso": {"feature_point": "neckFront", "position": [5, 40],
                                          "up": [0, 1], "segment": "torso"}},
        "switch": {"at_step": 50, "dressed_after": [order[::-1]]}}}})


def test_outfit_file(shared_data, tmp_path):
    outfit = load_outfit_file(outfit_file(tmp_path, shared_data, "tucked", ["shirt", "skirt"]))
    assert outfit.name == "tucked" and outfit.body == "mannequin:M"
    assert list(outfit.garments) == ["skirt", "shirt"]
    assert outfit.garments["shirt"].source == "tucked"
    assert [x.name for x in outfit.garments["shirt"].garments] == ["shirt"]
    assert outfit.dressed_after == [("shirt", "skirt")]
    shirt_panels = list(outfit.garments["shirt"].panels)
    assert outfit.overrides == ([OrderOverride(("skirt", "front"), ("shirt", p)) for p in shirt_panels]
                                + [OrderOverride(("skirt", "back"), ("shirt", "left_ftorso"))])
    anchor = outfit.garments["shirt"].panels["left_ftorso"].anchor
    assert (anchor.feature_point, anchor.position) == ("neckFront", pytest.approx((0.05, 0.4)))
    assert outfit.switch.at_step == 50 and outfit.switch.dressed_after == [("skirt", "shirt")]


def test_two_outfits_order_the_same_garments_differently(shared_data, tmp_path):
    store = GarmentStore(None)
    reports = import_paths(store, [outfit_file(tmp_path, shared_data, "tucked", ["shirt", "skirt"]),
                                   outfit_file(tmp_path, shared_data, "untucked", ["skirt", "shirt"])])
    assert [(r.garments, r.patterns, r.stitches) for r in reports] == [(["skirt", "shirt"], 10, 22)] * 2
    order = set(rows(store, """SELECT ?o ?a ?b WHERE {
        ?o g:hasGarment ?a, ?b . ?a g:isDressedAfter ?b }"""))
    assert order == {(instance("outfit", "tucked").value, instance("tucked", "shirt").value,
                      instance("tucked", "skirt").value),
                     (instance("outfit", "untucked").value, instance("untucked", "skirt").value,
                      instance("untucked", "shirt").value)}
    overrides = rows(store, f"""SELECT ?a ?b WHERE {{ ?o a g:OrderOverride ;
        g:inOutfit {instance("outfit", "tucked")} ; g:afterPattern ?a ; g:beforePattern ?b }}""")
    assert len(overrides) == 9
    assert (instance("tucked", "skirt", "front").value,
            instance("tucked", "shirt", "right_sleeve_b").value) in overrides
    pattern = instance("untucked", "shirt", "left_ftorso")
    assert rows(store, f"SELECT ?fp WHERE {{ ?fp g:liesOn {pattern} }}") == [(g("neckFront").value,)]
    (body,) = rows(store, f'SELECT ?b WHERE {{ {instance("outfit", "tucked")} g:body ?b }}')[0]
    assert body == "mannequin:M"


def test_library(tmp_path):
    garments, outfits = library_garments(), library_outfits()
    with pytest.raises(InputError, match="no such outfit"):
        resolve_outfit("no-such-outfit")
    if not garments:
        pytest.skip("the library garment files are not there yet")
    store = GarmentStore(None)
    reports = import_paths(store, ["library"])
    assert len(reports) == len(garments) + len(outfits)
    for name, path in outfits.items():
        assert resolve_outfit(name) == path
        assert load_outfit_file(path).garments


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "seamantic", *args], capture_output=True, text=True,
                          cwd=cwd)


def test_import_and_info_commands(shared_data, tmp_path):
    store = tmp_path / "store"
    done = cli("import", str(shared_data / "garmentcode"), str(shared_data / "gpg/skirt_2_panels.json"),
               "--store", str(store), "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    imported = json.loads(done.stdout)["imported"]
    assert [(Path(r["file"]).name, r["garments"], r["patterns"], r["stitches"]) for r in imported] == [
        ("dress_pencil_specification.json", ["dress_pencil"], 6, 23),
        ("hoody_mean_specification.json", ["hoody_mean"], 6, 12),
        ("js_mean_all_specification.json", ["js_mean_all"], 12, 57),
        ("shirt_mean_specification.json", ["shirt_mean"], 8, 18),
        ("skirt_2_panels.json", ["skirt_2_panels"], 2, 4)]
    done = cli("info", "--store", str(store), "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    info = json.loads(done.stdout)
    assert {k: info[k] for k in ("garments", "patterns", "seams", "outfits", "anchors")} == {
        "garments": 5, "patterns": 34, "seams": 114, "outfits": 0, "anchors": 0}
    assert info["triples"]["tbox"] > 0 and info["triples"]["asserted"] > 0
    assert info["triples"]["inferred"] == info["triples"]["order"] == 0
    table = cli("info", "--store", str(store), cwd=tmp_path).stdout
    assert "garments" in table and "asserted" in table
