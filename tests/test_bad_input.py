"""Broken garment and outfit files, made from the shared data in tmp_path, through the real CLI.

Each must exit 2 with one line on stderr that names the file (and panel/edge/stitch where it
helps), no traceback, and leave the store exactly as it was.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pyoxigraph as ox
import pytest

from kb.namespaces import Graphs

SHIRT = "garmentcode/shirt_mean_specification.json"
SKIRT = "gpg/skirt_2_panels.json"
CASES = {}


def case(fn):
    CASES[fn.__name__] = fn
    return fn


def raw(data: Path, name: str = SHIRT) -> dict:
    return json.loads((data / name).read_text())


def write(folder: Path, name: str, spec: dict) -> Path:
    path = folder / name
    path.write_text(json.dumps(spec))
    return path


def with_sample_edge(data: Path, kind: str) -> tuple[dict, str, int]:
    """A sample specification with an edge of this curvature type: (spec, panel, edge index)."""
    for f in sorted((data / "garmentcode-samples").glob("*/*_specification.json")):
        spec = json.loads(f.read_text())
        for name, panel in spec["pattern"]["panels"].items():
            for i, edge in enumerate(panel["edges"]):
                if edge.get("curvature", {}).get("type") == kind:
                    return spec, name, i
    raise AssertionError(f"no {kind} edge in the samples")


@case
def invalid_json(d, data):
    path = d / "truncated.json"
    path.write_text((data / SHIRT).read_text()[:700])
    return [path], ["truncated.json", "invalid JSON"]


@case
def endpoint_out_of_range(d, data):
    spec = raw(data)
    spec["pattern"]["panels"]["left_ftorso"]["edges"][2]["endpoints"] = [2, 99]
    return [write(d, "endpoint.json", spec)], ["'left_ftorso'", "edge 2", "endpoint 99 out of range"]


@case
def unknown_curvature_type(d, data):
    spec = raw(data)
    spec["pattern"]["panels"]["left_btorso"]["edges"][1]["curvature"]["type"] = "spline"
    return [write(d, "curve.json", spec)], ["'left_btorso'", "edge 1", "unknown curvature type"]


@case
def stitch_to_missing_panel(d, data):
    spec = raw(data)
    spec["pattern"]["stitches"][3][0]["panel"] = "cape"
    return [write(d, "nopanel.json", spec)], ["nopanel.json", "stitch 3", "no panel 'cape'"]


@case
def stitch_to_missing_edge(d, data):
    spec = raw(data)
    spec["pattern"]["stitches"][0][1]["edge"] = 42
    panel = spec["pattern"]["stitches"][0][1]["panel"]
    return [write(d, "noedge.json", spec)], ["stitch 0", f"'{panel}'", "no edge 42"]


@case
def edge_in_two_stitches(d, data):
    spec = raw(data)
    stitches = spec["pattern"]["stitches"]
    first = stitches[0][0]
    stitches.append([dict(first), dict(stitches[1][0])])
    return [write(d, "twice.json", spec)], [f"stitch {len(stitches) - 1}",
                                            f"'{first['panel']}', edge {first['edge']}", "already sewn"]


@case
def panel_with_two_vertices(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["panels"]["back"]["vertices"] = [[0, 0], [10, 0]]
    return [write(d, "thin.json", spec)], ["thin.json", "'back'", "2 vertices"]


@case
def non_numeric_vertex(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["panels"]["front"]["vertices"][1] = ["20", 30]
    return [write(d, "text.json", spec)], ["'front'", "vertex 1", "2 numbers"]


@case
def open_outline(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["panels"]["front"]["edges"][0]["endpoints"] = [3, 4]
    return [write(d, "open.json", spec)], ["open.json", "'front'", "open outline", "edge 0"]


@case
def wrong_unit_text(d, data):
    spec = raw(data, SKIRT)
    spec["properties"]["units_in_meter"] = "cm"
    return [write(d, "unit.json", spec)], ["unit.json", "wrong unit"]


@case
def wrong_unit_zero(d, data):
    spec = raw(data, SKIRT)
    spec["properties"]["units_in_meter"] = 0
    return [write(d, "zero.json", spec)], ["zero.json", "wrong unit"]


@case
def missing_unit(d, data):
    spec = raw(data, SKIRT)
    del spec["properties"]["units_in_meter"]
    return [write(d, "nounit.json", spec)], ["nounit.json", "wrong unit"]


@case
def sewn_to_itself(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["stitches"][1][1] = dict(spec["pattern"]["stitches"][1][0])
    return [write(d, "self.json", spec)], ["stitch 1", "to itself"]


@case
def one_sided_stitch(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["stitches"][2] = spec["pattern"]["stitches"][2][:1]
    return [write(d, "side.json", spec)], ["side.json", "stitch 2", "has 1"]


@case
def bad_third_stitch_element(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["stitches"][0].append("inside_out")
    return [write(d, "third.json", spec)], ["stitch 0", "right_wrong"]


@case
def malformed_circle(d, data):
    spec, panel, i = with_sample_edge(data, "circle")
    spec["pattern"]["panels"][panel]["edges"][i]["curvature"]["params"] = [-4, 0, 1]
    return [write(d, "circle.json", spec)], [f"'{panel}'", f"edge {i}", "circle curvature"]


@case
def cubic_with_one_control_point(d, data):
    spec, panel, i = with_sample_edge(data, "cubic")
    curvature = spec["pattern"]["panels"][panel]["edges"][i]["curvature"]
    curvature["params"] = curvature["params"][:1]
    return [write(d, "cubic.json", spec)], [f"'{panel}'", f"edge {i}", "cubic curvature needs 2"]


@case
def malformed_gpg_curvature(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["panels"]["front"]["edges"][3]["curvature"] = [0.5]
    return [write(d, "gpgcurve.json", spec)], ["'front'", "edge 3", "curvature"]


@case
def duplicate_panel_name(d, data):
    spec = raw(data, SKIRT)
    front = json.dumps(spec["pattern"]["panels"]["front"])
    text = json.dumps(spec).replace('"panels": {', f'"panels": {{"front": {front}, ', 1)
    path = d / "dup.json"
    path.write_text(text)
    return [path], ["dup.json", "duplicate name 'front'"]


@case
def no_panels(d, data):
    spec = raw(data, SKIRT)
    spec["pattern"]["panels"] = {}
    return [write(d, "empty.json", spec)], ["empty.json", "no panels"]


@case
def not_a_garment_file(d, data):
    return [data / "garmentcode/ggg_body_segmentation.json"], ["ggg_body_segmentation.json",
                                                               "neither a garment"]


@case
def anchor_unknown_feature_point(d, data):
    spec = raw(data)
    spec["seamantic"] = {"anchors": {"left_ftorso": {"feature_point": "belly", "position": [0, 0],
                                                     "up": [0, 1], "segment": "torso"}}}
    return [write(d, "fp.json", spec)], ["fp.json", "left_ftorso", "unknown feature point 'belly'"]


@case
def anchor_unknown_segment(d, data):
    spec = raw(data)
    spec["seamantic"] = {"anchors": {"left_ftorso": {"feature_point": "leftNipple", "position": [0, 0],
                                                     "up": [0, 1], "segment": "tail"}}}
    return [write(d, "seg.json", spec)], ["seg.json", "left_ftorso", "unknown segment 'tail'"]


@case
def anchor_on_unknown_panel(d, data):
    spec = raw(data)
    spec["seamantic"] = {"anchors": {"cape": {"feature_point": "neckBack", "position": [0, 0],
                                              "up": [0, 1], "segment": "neck"}}}
    return [write(d, "cape.json", spec)], ["cape.json", "unknown panel 'cape'"]


@case
def bad_garment_type(d, data):
    spec = raw(data)
    spec["seamantic"] = {"garment": {"name": "shirt", "type": "Toga"}}
    return [write(d, "toga.json", spec)], ["toga.json", "garment/type", "unknown type 'Toga'"]


def outfit(d: Path, data: Path, **changes) -> dict:
    spec = {"name": "look", "body": "mannequin:M",
            "garments": {"shirt": os.path.relpath(data / SHIRT, d),
                         "skirt": os.path.relpath(data / SKIRT, d)},
            "dressed_after": [["shirt", "skirt"]]}
    return {"seamantic": {"outfit": {**spec, **changes}}}


@case
def outfit_unknown_garment(d, data):
    spec = outfit(d, data)
    spec["seamantic"]["outfit"]["garments"]["hat"] = "sombrero"
    return [write(d, "outfit.json", spec)], ["outfit.json", "'hat'", "unknown garment 'sombrero'"]


@case
def outfit_order_names_absent_garment(d, data):
    spec = outfit(d, data, dressed_after=[["shirt", "cape"]])
    return [write(d, "order.json", spec)], ["order.json", "dressed_after[0]", "'cape'", "not in the outfit"]


@case
def outfit_override_names_absent_pattern(d, data):
    spec = outfit(d, data, overrides=[{"pattern": "shirt/cuff", "dressed_after": "skirt"}])
    return [write(d, "override.json", spec)], ["override.json", "overrides[0]", "no pattern 'cuff'"]


@case
def outfit_schema_error(d, data):
    spec = outfit(d, data, colour="red")
    return [write(d, "schema.json", spec)], ["schema.json", "seamantic block", "colour"]


@case
def outfit_with_a_broken_garment(d, data):
    broken = raw(data, SKIRT)
    broken["properties"]["units_in_meter"] = -1
    write(d, "bad_skirt.json", broken)
    spec = outfit(d, data)
    spec["seamantic"]["outfit"]["garments"]["skirt"] = "bad_skirt.json"
    return [write(d, "brokenlook.json", spec)], ["brokenlook.json", "'skirt'", "bad_skirt.json", "wrong unit"]


@case
def second_of_two_files_is_bad(d, data):
    good = write(d, "first_good.json", raw(data))
    spec = raw(data, SKIRT)
    spec["pattern"]["stitches"][0][0]["edge"] = 17
    return [good, write(d, "second_bad.json", spec)], ["second_bad.json", "stitch 0", "no edge 17"]


@case
def bad_file_in_a_folder(d, data):
    folder = d / "folder"
    folder.mkdir()
    write(folder, "good.json", raw(data, SKIRT))
    spec = raw(data)
    spec["pattern"]["panels"]["right_sleeve_f"]["edges"][0]["endpoints"][1] = 40
    write(folder, "worse.json", spec)
    return [folder], ["worse.json", "'right_sleeve_f'", "edge 0", "endpoint 40"]


@case
def same_name_twice(d, data):
    (d / "a").mkdir()
    (d / "b").mkdir()
    return [write(d / "a", "twin.json", raw(data, SKIRT)), write(d / "b", "twin.json", raw(data))], \
        ["twin.json", "'twin'"]


@case
def missing_path(d, data):
    return [d / "nowhere.json"], ["nowhere.json", "no such file"]


@pytest.fixture(scope="module")
def store(shared_data, tmp_path_factory) -> Path:
    """An on-disk store that already holds a good import."""
    path = tmp_path_factory.mktemp("bad") / "store"
    done = seamantic("import", str(shared_data / SKIRT), "--store", str(path))
    assert done.returncode == 0, done.stderr
    return path


def seamantic(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "seamantic", *args], capture_output=True, text=True)


def snapshot(path: Path) -> set:
    return set(ox.Store.read_only(str(path)))


@pytest.mark.parametrize("name", CASES)
def test_bad_input(name, shared_data, store, tmp_path):
    paths, fragments = CASES[name](tmp_path, shared_data)
    before = snapshot(store)
    assert any(q.graph_name == Graphs.ASSERTED for q in before)
    done = seamantic("import", *map(str, paths), "--store", str(store))
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and lines[0].startswith("seamantic: error: "), done.stderr
    assert "Traceback" not in done.stderr
    for fragment in fragments:
        assert fragment in lines[0]
    assert snapshot(store) == before
