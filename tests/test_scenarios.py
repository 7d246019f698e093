"""The paper's scenarios (Figs. 4-8 and the swapped sleeves) dressed end to end with the semantic
layering pass: clean layering at the end, and each garment lies where its dressing order or anchors
put it, measured by the body's signed distance where garments overlap.

All six scenarios are dressed once per module, in two groups, at 3 cm, 60 drape steps (Fig. 8: 60, its
switch, 60 more), with the solver's cloth contacts on and a frame every ``EVERY`` steps; the drape
pictures and a contact sheet are written too. The drapes are reproducible (conftest.py), so each test
checks one drape's outcome, the same on every run; how often a drape ends clean over the orders in
which several threads' atomics happen is measured by benchmarks/scenario_reliability.py (README)."""

import numpy as np
import pytest
from PIL import Image

from kb.errors import InputError
from seamantic.dress import body_scene
from seamantic.scenarios import (
    EDGE_LENGTH,
    SCENARIOS,
    contact_sheet_png,
    garment_mesh,
    layer_order,
    run_scenarios,
)

ORDERS, SHAPES = ("fig4", "fig5", "fig8"), ("fig6", "fig7", "sleeves")
"""The scenarios in two module-wide drapes, each on one worker (see conftest.py): those whose garment
orders are compared with each other, and the rest."""
orders, shapes = pytest.mark.xdist_group("scenario-orders"), pytest.mark.xdist_group("scenario-shapes")

STEPS = 60
EVERY = 6
RADIUS = 0.02
"""Overlap radius (m): an outer vertex overlaps where the inner cloth is this close."""
SWITCH_BOUND = 30
"""Steps after Fig. 8's switch within which its layer violation falls to 0.5 % (recorded: see the test)."""


def _dress(tmp_path_factory, names):
    out = tmp_path_factory.mktemp("scenarios")
    return out, run_scenarios(out, names=names, max_steps=STEPS, metrics_every=EVERY, self_collision=True)


@pytest.fixture(scope="module")
def ordered(tmp_path_factory):
    return _dress(tmp_path_factory, ORDERS)


@pytest.fixture(scope="module")
def shaped(tmp_path_factory):
    return _dress(tmp_path_factory, SHAPES)


@pytest.fixture
def dressed(request):
    """The drape of the test's group: ``ordered`` or ``shaped``."""
    group = next(request.node.iter_markers("xdist_group")).args[0]
    return request.getfixturevalue("ordered" if group == "scenario-orders" else "shaped")


def order(dressed, name, outer, inner):
    return layer_order(dressed[1][name], name, outer, inner, EDGE_LENGTH, RADIUS)


def scenarios(names=SCENARIOS) -> list:
    """Each of ``names`` as a test parameter in its drape's group."""
    return [pytest.param(n, marks=orders if n in ORDERS else shapes) for n in names]


@pytest.mark.parametrize("name", scenarios())
def test_final_layering_is_clean(dressed, name):
    result = dressed[1][name]
    assert not result.nan
    assert result.extra["layer_violation_pct"] <= 0.5
    assert result.extra["cloth_intersections"] == 0


@pytest.mark.parametrize("name", scenarios([n for n in SCENARIOS if n != "sleeves"]))
def test_no_cloth_edge_through_the_body(dressed, name):
    """GarmentCode's failure test at its strictest: no edge of any garment passes through the body (a
    seam that closed across a limb leaves some, a trouser leg's inseam across the ankle), and at most
    1 % of the cloth vertices are inside it. Not for the swapped sleeves: each sleeve is sewn to the
    armhole on the other side, so the jacket is stretched across the chest, as the scenario means to show."""
    result = dressed[1][name]
    assert result.edges_through_body == 0
    assert result.penetrating_vertices_pct <= 1.0


@orders
def test_fig4_shirt_lies_over_the_trousers(dressed):
    shirt = order(dressed, "fig4", ["shirt"], ["trousers"])
    assert shirt.vertices > 50 and shirt.in_order_pct >= 95 and shirt.mean_gap_mm > 0


@orders
def test_fig5_follows_the_reversed_order(dressed):
    """Fig. 5 differs from Fig. 4 only by the order, and the sign of (shirt - trousers) flips."""
    trousers = order(dressed, "fig5", ["trousers"], ["shirt"])
    assert trousers.vertices > 50 and trousers.in_order_pct >= 95
    fig4, fig5 = (order(dressed, n, ["shirt"], ["trousers"]) for n in ("fig4", "fig5"))
    assert fig4.mean_gap_mm > 0 > fig5.mean_gap_mm


@shapes
def test_fig6_pullover_over_shirt_and_trousers_collar_not_under_it(dressed):
    """The pullover lies over the shirt and the trousers; the collar, stated over everything, rises from
    the shirt's neckline above the pullover's lower one and is nowhere under the pullover."""
    for inner in ("shirt", "trousers"):
        pullover = order(dressed, "fig6", ["pullover"], [inner, "shirt/collar"] if inner == "shirt" else [inner])
        assert pullover.vertices > 50 and pullover.in_order_pct >= 95, inner
    collar = order(dressed, "fig6", ["shirt/collar"], ["pullover"])
    assert collar.vertices == 0 or (collar.in_order_pct >= 90 and collar.mean_gap_mm > 0)


@shapes
@pytest.mark.xfail(reason="a straight band collar stands above the pullover's neckline; a turn-down one placed "
                          "folded flips up while the seams close, and one turned down by a fold once the outfit is on "
                          "did not end over the pullover reliably (README, Semantic layering; branch wip/collar-fold)",
                   strict=True)
def test_fig6_collar_lies_over_the_pullover(dressed):
    collar = order(dressed, "fig6", ["shirt/collar"], ["pullover"])
    assert collar.vertices > 5 and collar.in_order_pct >= 90 and collar.mean_gap_mm > 0


@shapes
def test_fig7_dress_is_worn_back_to_front(dressed):
    x = dressed[1]["fig7"].positions["dress"]
    panel = garment_mesh("fig7", "dress", EDGE_LENGTH).panel_of_vertex
    assert np.mean(x[panel == "front", 2] < 0) >= 0.9
    assert np.mean(x[panel == "back", 2] > 0) >= 0.9


def _axis_distance(hull, points):
    t, _, r = hull.to_cylindrical(points)
    return np.hypot(r, np.maximum(0.0, np.maximum(t - hull.length, -t)))


@shapes
def test_sleeves_left_sleeve_around_the_right_arm(dressed):
    result = dressed[1]["sleeves"]
    x, panel = result.positions["jacket"], garment_mesh("sleeves", "jacket", EDGE_LENGTH).panel_of_vertex
    hulls = body_scene(result.body)[1]
    for side, arm, other in (("left", "rightArm", "leftArm"), ("right", "leftArm", "rightArm")):
        sleeve = x[np.char.startswith(panel.astype(str), f"{side}_sleeve")]
        closer = _axis_distance(hulls[arm], sleeve) < _axis_distance(hulls[other], sleeve)
        assert closer.mean() >= 0.75, side


@orders
def test_fig8_switch_reorders_within_the_bound(dressed):
    """After the switch the layer violation falls to 0.5 % within a bound; the steps are recorded."""
    result = dressed[1]["fig8"]
    at = result.switched_at
    assert at == STEPS  # run_scenarios: the switch after at most the scenarios' drape steps
    after = [f for f in result.frames if f["step"] > at]
    reached = next(f["step"] - at for f in after if f["layer_violation_pct"] <= 0.5)
    print(f"fig8: layer violation <= 0.5 % {reached} steps after the switch")
    assert reached <= SWITCH_BOUND


@orders
def test_fig8_ends_in_the_order_of_fig5(dressed):
    trousers = order(dressed, "fig8", ["trousers"], ["shirt"])
    assert trousers.vertices > 50 and trousers.in_order_pct >= 95 and trousers.mean_gap_mm > 0


@orders
def test_contact_sheet_holds_the_scenarios(dressed):
    out, results = dressed
    sheet = contact_sheet_png(results, out / "scenarios.png")
    with Image.open(sheet) as image:
        tile = Image.open(out / "fig4" / "drape.png")
        assert image.width == 2 * tile.width and image.height > 2 * tile.height  # 3 tiles: 2 rows


def test_unknown_scenario_is_bad_input(tmp_path):
    with pytest.raises(InputError, match="unknown scenario 'fig9'"):
        run_scenarios(tmp_path, names=["fig9"])
