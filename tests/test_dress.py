"""``seamantic dress``: every library garment on S, M, XL and GarmentCode's mean body, and the four
GarmentCode patterns on the mean body, drape without NaN, inside the body, open seams or edges
through the body; the order switch recomputes the layers; the command writes everything at once.

The meshes are coarse (3 cm) and single garments drape without self contacts, so that each case
takes seconds; bodies and SDFs are cached per process (``seamantic.dress.body_scene``)."""

import json

import numpy as np
import pytest

from kb.errors import InputError
from kb.library import library_garments
from seamantic.cli import main
from seamantic.dress import body_scene, dress

EDGE = 0.03
STEPS = 60
GARMENTCODE = ["dress_pencil", "hoody_mean", "js_mean_all", "shirt_mean"]


def check_drape(result, spec: str) -> None:
    """The acceptance criteria, and the garments still hang on the body (none fell off)."""
    assert not result.nan
    assert result.penetrating_vertices_pct <= 1.0
    assert result.seam_gap_p95_mm < 3.0
    assert result.edges_through_body == 0
    height = body_scene(spec)[0].vertices[:, 1].max()
    for name, x in result.positions.items():
        assert x[:, 1].max() > 0.45 * height, f"{name} fell off {spec}"


@pytest.fixture(scope="module")
def mean_body(shared_data):
    return str(shared_data / "garmentcode" / "mean_all.obj")


KNOWN: dict[tuple[str, str], str] = {}
"""Cases that do not meet the criteria yet, and why (see the report of the dressing issue)."""


def cases(garments: list[str], bodies: list[str]) -> list:
    return [pytest.param(g, b, marks=pytest.mark.xfail(reason=KNOWN[g, b]) if (g, b) in KNOWN else ())
            for g in garments for b in bodies]


@pytest.mark.parametrize("garment, body", cases(sorted(library_garments()),
                                                ["mannequin:S", "mannequin:M", "mannequin:XL", "mean_all"]))
def test_library_garment_drapes(garment, body, mean_body):
    spec = mean_body if body == "mean_all" else body
    result = dress(garment, spec, edge_length=EDGE, max_steps=STEPS, self_collision=False, metrics_every=10)
    check_drape(result, spec)


@pytest.mark.parametrize("pattern, body", cases(GARMENTCODE, ["mean_all"]))
def test_garmentcode_pattern_drapes_on_the_mean_body(pattern, body, shared_data):
    folder = shared_data / "garmentcode"
    spec = str(folder / ("mean_all_apart.obj" if pattern == "js_mean_all" else f"{body}.obj"))
    result = dress(str(folder / f"{pattern}_specification.json"), spec, edge_length=EDGE, max_steps=STEPS,
                   self_collision=False, metrics_every=10)
    check_drape(result, spec)


def test_an_outfit_stops_once_static():
    """Resting self contacts jitter by tenths of a millimetre a step; the static test takes each
    vertex's motion net over a window, so Fig. 4 stops once it hangs, long before the step limit."""
    result = dress("fig4", edge_length=EDGE, max_steps=400)
    assert result.stopped_by == "static" and 40 < result.steps < 120
    check_drape(result, "mannequin:M")
    assert result.extra["cloth_intersections"] == 0 and result.extra["layer_violation_pct"] <= 0.5


def test_switch_recomputes_the_layers_through_the_reasoner(tmp_path):
    outfit = tmp_path / "switched.json"
    outfit.write_text(json.dumps({"seamantic": {"outfit": {
        "name": "switched", "garments": {"shirt": "shirt", "trousers": "trousers"},
        "dressed_after": [["shirt", "trousers"]], "switch": {"at_step": 3, "dressed_after": [["trousers", "shirt"]]}}}}))
    frames = []
    result = dress(str(outfit), edge_length=0.06, max_steps=4, self_collision=False,
                   progress=lambda step, frame: frames.append(step))
    assert frames == [1, 2, 3, 4] and result.steps == 4 and result.stopped_by == "step_limit"
    assert set(result.layers["trousers"]) == {1} and set(result.layers["shirt"]) == {0}
    assert result.switched_at == 3
    early = dress(str(outfit), edge_length=0.06, max_steps=4, self_collision=False, switch_at=1)
    assert early.switched_at == 1 and set(early.layers["trousers"]) == {1}
    late = dress(str(outfit), edge_length=0.06, max_steps=4, self_collision=False, switch_at=9)
    assert late.switched_at is None and set(late.layers["trousers"]) == {0} and set(late.layers["shirt"]) == {1}
    assert {"layer_violation_pct", "cloth_intersections"} <= set(result.extra)
    assert [f["step"] for f in result.frames] == [1, 2, 3, 4]


def test_fig6_collar_is_layered_over_the_pullover():
    result = dress("fig6", edge_length=0.06, max_steps=1, self_collision=False)
    layers = {name: sorted(set(layer)) for name, layer in result.layers.items()}
    assert layers == {"shirt": [0, 3], "trousers": [1], "pullover": [2]}


def test_command_warns_where_a_layer_is_too_tight_over_the_one_under_it(tmp_path, capsys):
    """At 6 cm the cloth is 22.5 mm thick, so layers round a segment need 14 cm of girth between them:
    the pullover has less over the shirt round the torso and the arms (``physics.ease``)."""
    assert main(["dress", "fig6", "--edge-length", "0.06", "--max-steps", "1", "--no-semantic", "--json",
                 "--out", str(tmp_path / "fig6")]) == 0
    captured = capsys.readouterr()
    tight = json.loads(captured.out)["tight_layers"]
    assert sorted(t.split(":")[0] for t in tight) == [f"pullover over shirt round {h}"
                                                     for h in ("leftArm", "rightArm", "torso")]
    assert all("layers 22.5 mm apart need 14.1 cm" in t for t in tight)
    assert [line.removeprefix("warning: ") for line in captured.err.splitlines() if line.startswith("warning:")] == tight


def test_reproducible_drapes_are_the_same_bit_for_bit():
    """Two garments in contact, with the layering pass: the spatial hash, the contact lists and the
    constraint sums, whose atomics' order varies on several threads, give the same floats on one."""
    first, second = (dress("fig4", edge_length=0.05, max_steps=8, reproducible=True) for _ in range(2))
    assert first.extra["cloth_intersections"] == second.extra["cloth_intersections"]
    for name, x in first.positions.items():
        assert np.array_equal(x, second.positions[name]), name


def test_edge_contacts_reach_the_cloth_contacts(capsys):
    with pytest.raises(InputError, match="unknown edge contacts 'some'"):
        dress("fig4", edge_length=0.06, max_steps=1, edge_contacts="some")
    with pytest.raises(SystemExit) as usage:
        main(["dress", "fig4", "--edge-contacts", "some"])
    assert usage.value.code == 2 and "argument --edge-contacts: invalid choice: 'some'" in capsys.readouterr().err


def test_command_writes_meshes_metrics_and_picture(tmp_path, capsys):
    out = tmp_path / "skirt"
    assert main(["dress", "skirt", "--out", str(out), "--json", "--edge-length", "0.04", "--max-steps", "40",
                 "--no-semantic"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert {"steps", "stopped_by", "seconds", "penetrating_vertices_pct", "seam_gap_p95_mm", "nan",
            "edges_through_body", "layer_violation_pct", "cloth_intersections"} <= set(summary)
    assert sorted(p.name for p in out.iterdir()) == ["drape.png", "metrics.json", "skirt.glb", "skirt.obj",
                                                      "skirt.ply"]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["final"]["steps"] == summary["steps"] == len(metrics["frames"])
    assert metrics["frames"][-1]["seam_gap_p95_mm"] == pytest.approx(summary["seam_gap_p95_mm"])
    assert not np.isnan(metrics["frames"][0]["kinetic_energy_j"])


@pytest.mark.parametrize("argv, message", [
    (["no-such-outfit"], "no-such-outfit: no such outfit or garment file"),
    (["skirt", "--material", "silk"], "unknown material 'silk'"),
    (["skirt", "--edge-length", "0"], "edge length must be positive"),
    (["skirt", "--coarse-edge-length", "-0.03"], "the coarse edge length must be positive, got -0.03 m"),
    (["skirt", "--body", "nobody.obj"], "nobody.obj: not a body"),
    (["fig4", "--switch-at", "5"], "fig4.json: no order switch to move to step 5"),
    (["fig8", "--switch-at", "0"], "the switch step must be at least 1, got 0"),
    (["fig4", "--reproducible", "--arch", "cuda"], "a reproducible run needs the cpu arch, not 'cuda'"),
])
def test_bad_input_exits_2_and_writes_nothing(argv, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["dress", *argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
