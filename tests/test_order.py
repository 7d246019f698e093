"""Dressing order: the default rule with explicit overrides, layers, cycles (reasoning.order/layers)."""

import json

import pyoxigraph as ox
import pytest

from kb.errors import InputError
from kb.namespaces import RDF, RDFS, Graphs, g, instance
from kb.store import GarmentStore
from reasoning.layers import layers
from reasoning.order import CycleError
from seamantic.cli import main

TYPE, LABEL = ox.NamedNode(RDF + "type"), ox.NamedNode(RDFS + "label")
GARMENTS = {"shirt": ["front", "back", "collar"], "trousers": ["left", "right"], "pullover": ["front", "back"]}


def outfit(after: list[tuple[str, str]], overrides: list[tuple[str, str]], name: str = "fig6") -> GarmentStore:
    """A store with one outfit of GARMENTS; ``after``: garment pairs, ``overrides``: "g/p" pairs."""
    store = GarmentStore(None)
    o = instance("outfit", name)
    quads = [ox.Quad(o, TYPE, g("Outfit"), Graphs.ASSERTED), ox.Quad(o, LABEL, ox.Literal(name), Graphs.ASSERTED)]
    for gar, panels in GARMENTS.items():
        gi = instance(name, gar)
        quads += [ox.Quad(gi, TYPE, g("Garment"), Graphs.ASSERTED), ox.Quad(gi, LABEL, ox.Literal(gar), Graphs.ASSERTED),
                  ox.Quad(o, g("hasGarment"), gi, Graphs.ASSERTED)]
        for p in panels:
            quads += [ox.Quad(gi, g("hasPart"), instance(name, gar, p), Graphs.ASSERTED),
                      ox.Quad(instance(name, gar, p), LABEL, ox.Literal(p), Graphs.ASSERTED)]
    quads += [ox.Quad(instance(name, a), g("isDressedAfter"), instance(name, b), Graphs.ASSERTED) for a, b in after]
    for k, (a, b) in enumerate(overrides):
        node = instance("outfit", name, "override", str(k))
        quads += [ox.Quad(node, TYPE, g("OrderOverride"), Graphs.ASSERTED),
                  ox.Quad(node, g("inOutfit"), o, Graphs.ASSERTED),
                  ox.Quad(node, g("afterPattern"), instance(name, *a.split("/")), Graphs.ASSERTED),
                  ox.Quad(node, g("beforePattern"), instance(name, *b.split("/")), Graphs.ASSERTED)]
    store.add(quads)
    return store


FIG6 = ([("trousers", "shirt"), ("pullover", "trousers")],
        [("shirt/collar", "pullover/front"), ("shirt/collar", "pullover/back")])


def by_pattern(store, name="fig6"):
    return {r["pattern"]: r for r in layers(store, instance("outfit", name).value)}


def test_fig6_collar_over_pullover():
    store = outfit(*FIG6)
    rows = by_pattern(store)
    assert {p: r["layer"] for p, r in rows.items()} == {
        "shirt/front": 0, "shirt/back": 0, "trousers/left": 1, "trousers/right": 1,
        "pullover/front": 2, "pullover/back": 2, "shirt/collar": 3}
    assert rows["shirt/collar"]["source"] == "explicit"
    assert rows["trousers/left"]["source"] == "default"
    collar = instance("fig6", "shirt", "collar").value
    order = f"GRAPH <{Graphs.ORDER.value}>"
    pairs = [(r["a"].value, r["b"].value, r["s"].value) for r in store.query(
        f"SELECT * WHERE {{ {order} {{ ?n a g:PatternOrder ; g:afterPattern ?a ; g:beforePattern ?b ; "
        f"g:orderSource ?s }} }}")]
    assert {s for a, b, s in pairs if collar in (a, b)} == {"explicit"}
    assert len([1 for a, b, s in pairs if collar in (a, b)]) == 2
    assert {s for a, b, s in pairs if collar not in (a, b)} == {"default"}
    # 2 trousers x 2 shirt body + 2 pullover x 2 trousers + 2 explicit
    assert len(pairs) == 10
    assert len(list(store.query(f"SELECT * WHERE {{ {order} {{ ?x g:isDressedAfterP ?y }} }}"))) == 10
    layer = store.query(f"SELECT * WHERE {{ {order} {{ <{collar}> g:layer ?l }} }}")
    assert [int(r["l"].value) for r in layer] == [3]


def test_reversing_garment_order_reverses_layers():
    before = by_pattern(outfit([("trousers", "shirt"), ("pullover", "trousers")], []))
    after = by_pattern(outfit([("shirt", "trousers"), ("trousers", "pullover")], []))
    assert {p: r["layer"] for p, r in after.items()} == {p: 2 - r["layer"] for p, r in before.items()}
    assert all(r["source"] == "default" for r in after.values())


def test_unordered_patterns_have_source_none():
    rows = by_pattern(outfit([("trousers", "shirt")], []))
    assert rows["pullover/front"] == {**rows["pullover/front"], "layer": 0, "source": "none"}


def test_direct_cycle_names_it():
    store = outfit([("trousers", "shirt"), ("shirt", "trousers")], [])
    with pytest.raises(CycleError, match=r"fig6: dressing order has a cycle: (\w+/\w+ → ){2}\w+/\w+$"):
        layers(store, instance("outfit", "fig6").value)
    assert issubclass(CycleError, InputError)


def test_cycle_through_overrides_names_it():
    store = outfit([], [("shirt/front", "pullover/front"), ("pullover/front", "shirt/front")])
    with pytest.raises(CycleError) as err:
        layers(store, instance("outfit", "fig6").value)
    assert str(err.value) in ("fig6: dressing order has a cycle: shirt/front → pullover/front → shirt/front",
                              "fig6: dressing order has a cycle: pullover/front → shirt/front → pullover/front")


def test_cycle_through_three_garments():
    # trousers after shirt after pullover after trousers: a cycle of defaults only
    store = outfit([("trousers", "shirt"), ("pullover", "trousers"), ("shirt", "pullover")], [])
    with pytest.raises(CycleError, match="cycle: "):
        layers(store, instance("outfit", "fig6").value)


def test_cli_layers_imports_library_fig6(tmp_path, capsys):
    assert main(["layers", "fig6", "--store", str(tmp_path / "store"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    layer = {r["pattern"]: r["layer"] for r in out["patterns"]}
    source = {r["pattern"]: r["source"] for r in out["patterns"]}
    assert out["outfit"] == "fig6" and layer["shirt/collar"] == 3 and source["shirt/collar"] == "explicit"
    pullover = {n: v for n, v in layer.items() if n.startswith("pullover/")}
    assert pullover and set(pullover.values()) == {2}
    assert {v for n, v in layer.items() if n.startswith("shirt/") and n != "shirt/collar"} == {0}
    assert all(s == "default" for n, s in source.items() if n != "shirt/collar")
