"""The query library over the embedded store: headers, expected rows, params, formats, the CLI."""

import csv
import io
import json

import pyoxigraph as ox
import pytest
from kb_fixture import SAMPLE_PARAMS, build_store, library_store

from kb.errors import InputError
from kb.library import library_garments
from queries.library import PARAM_TYPES, library, load_query
from queries.runner import compact, format_result, run_query
from seamantic.cli import main


@pytest.fixture(scope="module")
def store():
    return build_store()


def rows(result):
    return [tuple(None if t is None else t.value for t in row) for row in result.rows]


def test_library_has_documented_queries():
    queries = library()
    assert len(queries) >= 12
    for name, q in queries.items():
        assert q.path.stem == name and q.answers, name
        assert all(p.type in PARAM_TYPES and p.meaning for p in q.params), name
        assert set(p.name for p in q.params) <= set(SAMPLE_PARAMS), name


def test_every_query_answers(store):
    for name, q in library().items():
        result = run_query(store, name, {p.name: SAMPLE_PARAMS[p.name] for p in q.params})
        assert result.rows, f"{name} found nothing in the fixture"


def test_garments_of_class_reads_asserted_and_inferred(store):
    result = run_query(store, "garments-of-class", {"class": "g:Dress"})
    assert sorted(r[1].rsplit("/", 1)[1] for r in rows(result)) == ["dress", "skirt"]
    result = run_query(store, "garments-of-class", {"class": "g:UpperGarment"})
    assert sorted(r[2] for r in rows(result)) == ["polo", "pullover", "shirt", "tee"]


def test_asserted_against_inferred(store):
    assert [r[1].rsplit("#")[1] for r in rows(run_query(store, "asserted-not-inferred", {}))] == ["Dress"]


def test_class_counts(store):
    counts = {r[0].rsplit("#")[1]: int(r[1]) for r in rows(run_query(store, "class-counts", {}))}
    assert counts == {"UpperGarment": 4, "Shirt": 2, "Dress": 2, "Pullover": 1, "Skirt": 1, "Trousers": 1}


def test_hull_queries(store):
    on_torso = rows(run_query(store, "patterns-on-hull", {"hull": "g:torso"}))
    assert len(on_torso) == 6
    garments = {r[1].split("/id/")[1]: int(r[2]) for r in rows(run_query(store, "garments-on-hull",
                                                                           {"hull": "g:torso"}))}
    assert garments == {"catalog/polo": 1, "catalog/tee": 1, "layered/pullover": 2, "layered/shirt": 2}


def test_order_queries(store):
    order = rows(run_query(store, "outfit-order", {"outfit": "id:outfit/layered"}))
    assert [(a.rsplit("/")[-1], b.rsplit("/")[-1]) for _, a, b in order] == [
        ("pullover", "shirt"), ("pullover", "trousers"), ("shirt", "trousers")]
    pairs = rows(run_query(store, "pattern-order", {"outfit": "id:outfit/layered"}))
    assert len(pairs) == 4 * 7 + 5 * 2 and [r[1:3] for r in pairs if r[3] == "explicit"] == [
        ("https://w3id.org/seamantic/id/layered/shirt/collar",
         "https://w3id.org/seamantic/id/layered/pullover/front")]


def test_conflicts_cycles_and_overrides(store):
    found = rows(run_query(store, "order-conflicts", {}))
    layered = [r for r in found if r[0].endswith("/layered")]
    assert [(r[1], r[2].rsplit("/", 2)[1:], r[3].rsplit("/", 2)[1:]) for r in layered] == [
        ("contradiction", ["shirt", "collar"], ["pullover", "front"])]
    cycles = {r[2].split("/id/")[1] for r in found if r[1] == "cycle"}
    assert cycles == {"looped/skirt/front", "looped/skirt/back", "looped/dress/front", "looped/dress/back"}
    overrides = rows(run_query(store, "layer-overrides", {}))
    assert [(r[1].split("/id/")[1], int(r[2]), int(r[4])) for r in overrides] == [
        ("layered/shirt/collar", 3, 2)]


def test_layers_are_innermost_first(store):
    layers = rows(run_query(store, "outfit-layers", {"outfit": "id:outfit/layered"}))
    assert [int(r[1]) for r in layers] == sorted(int(r[1]) for r in layers)
    assert {r[2].split("/id/")[1]: int(r[1]) for r in layers}["layered/trousers/lleg"] == 0


def test_pattern_counts_seams_sources_anchors(store):
    assert sorted((r[0].split("/id/")[1], int(r[1])) for r in
                  rows(run_query(store, "garments-min-patterns", {"n": "4"}))) == [
        ("catalog/polo", 4), ("catalog/tee", 4), ("layered/pullover", 4), ("layered/shirt", 5)]
    seams = rows(run_query(store, "garment-seams", {"garment": "id:layered/shirt"}))
    assert len(seams) == 5 and all(r[3] in "13" and r[5] in "13" for r in seams)
    assert len(rows(run_query(store, "garments-by-source", {"source": "catalog.json"}))) == 2
    assert [(r[0].split("/id/")[1], r[1].rsplit("#")[1]) for r in
            rows(run_query(store, "garments-missing-anchor", {}))] == [("looped/dress", "torsoAndLegs")]


def test_similar_garments_ranked_by_shared_relations(store):
    similar = rows(run_query(store, "similar-garments", {"garment": "id:layered/shirt"}))
    assert [(r[1].split("/id/")[1], int(r[2])) for r in similar] == [("catalog/polo", 3), ("catalog/tee", 2)]


@pytest.mark.parametrize("params, message", [
    ({}, "missing param class"),
    ({"class": "g:Dress", "colour": "red"}, "unknown param 'colour'"),
    ({"class": "Dress"}, "neither an absolute IRI"),
    ({"class": "zz:Dress"}, "neither an absolute IRI"),
    ({"class": "http://x/a b"}, "not a valid IRI"),
])
def test_bad_params_name_query_and_param(store, params, message):
    with pytest.raises(InputError, match=message) as err:
        run_query(store, "garments-of-class", params)
    assert "garments-of-class" in str(err.value)


def test_integer_param_is_checked(store):
    with pytest.raises(InputError, match="'n'.*not an xsd:integer"):
        run_query(store, "garments-min-patterns", {"n": "4.5"})
    assert rows(run_query(store, "garments-min-patterns", {"n": "+5"}))[0][1] == "5"


def test_updates_refused_unless_allowed(tmp_path):
    store = build_store()
    update = tmp_path / "drop.rq"
    update.write_text("DELETE WHERE { GRAPH g:x { ?s ?p ?o } } ; INSERT DATA { g:a g:b g:c }\n")
    before = store.count()
    with pytest.raises(InputError, match="update; refused"):
        run_query(store, update, {})
    assert store.count() == before
    run_query(store, update, {}, allow_update=True)
    assert store.count() == before + 1
    bad = tmp_path / "bad.rq"
    bad.write_text("SELEKT ?x WHERE { }")
    with pytest.raises(InputError, match="not a SPARQL query"):
        run_query(store, bad, {})


def test_json_and_csv_follow_the_sparql_formats(store):
    result = run_query(store, "garments-of-class", {"class": "g:Dress"})
    doc = json.loads(format_result(result, "json"))
    assert doc["head"]["vars"] == ["class", "garment", "label"]
    dress = next(b for b in doc["results"]["bindings"] if b["label"]["value"] == "dress")
    assert dress["class"] == {"type": "uri", "value": "https://w3id.org/seamantic/garment#Dress"}
    counts = json.loads(format_result(run_query(store, "class-counts", {}), "json"))
    assert counts["results"]["bindings"][0]["garments"] == {
        "type": "literal", "value": "4", "datatype": "http://www.w3.org/2001/XMLSchema#integer"}
    text = format_result(result, "csv")
    assert text.startswith("class,garment,label\r\n")
    assert ["https://w3id.org/seamantic/garment#Dress", "https://w3id.org/seamantic/id/looped/dress",
            "dress"] in list(csv.reader(io.StringIO(text)))[1:]
    assert "g:Dress  id:looped/dress" in format_result(result, "table")


def test_cli_query_list_and_run(tmp_path, capsys):
    build_store(tmp_path / "kb").flush()
    assert main(["query", "--list"]) == 0
    assert "similar-garments:" in capsys.readouterr().out
    assert main(["query", "garments-of-class", "--store", str(tmp_path / "kb"),
                 "--param", "class=g:Skirt", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [b["label"]["value"] for b in doc["results"]["bindings"]] == ["skirt"]
    assert main(["query", "garments-of-class", "--store", str(tmp_path / "kb"),
                 "--param", "class=g:Skirt> } #"]) == 2
    assert "garments-of-class" in capsys.readouterr().err
    assert main(["query", "no-such-query", "--store", str(tmp_path / "kb")]) == 2


def test_load_query_by_path():
    q = load_query(library()["class-counts"].path)
    assert q.name == "class-counts" and not q.params


@pytest.fixture(scope="module")
def lib():
    return library_store()


def test_library_kb_fig6_collar_over_pullover(lib):
    """The paper's example: the shirt's collar is put on over the pullover that covers the shirt."""
    order = rows(run_query(lib, "outfit-order", {"outfit": "id:outfit/fig6"}))
    assert [(a.rsplit("/")[-1], b.rsplit("/")[-1]) for _, a, b in order] == [
        ("pullover", "trousers"), ("trousers", "shirt")]
    overrides = rows(run_query(lib, "layer-overrides", {}))
    assert {r[1].split("/id/")[1] for r in overrides} == {"fig6/shirt/collar"}
    assert {r[3].split("/id/")[1].split("/")[1] for r in overrides} == {"pullover"}
    assert {(int(r[2]), int(r[4])) for r in overrides} == {(3, 2)}
    conflicts = rows(run_query(lib, "order-conflicts", {}))
    assert {(r[0].rsplit("/")[-1], r[1], r[2].split("/id/")[1]) for r in conflicts} == {
        ("fig6", "contradiction", "fig6/shirt/collar")}
    layers = rows(run_query(lib, "outfit-layers", {"outfit": "id:outfit/fig6"}))
    assert layers[-1][2].endswith("/fig6/shirt/collar") and int(layers[-1][1]) == 3


def test_library_kb_seams_sizes_and_sources(lib):
    shirt = library_garments()["shirt"]
    stitches = len(json.loads(shirt.read_text())["pattern"]["stitches"])
    assert len(rows(run_query(lib, "garment-seams", {"garment": "id:fig6/shirt"}))) == stitches
    biggest = rows(run_query(lib, "garments-min-patterns", {"n": "8"}))
    assert {r[0].split("/id/")[1] for r in biggest} == {"jacket/jacket", "sleeves/jacket"}
    by_source = rows(run_query(lib, "garments-by-source", {"source": "garments/shirt.json"}))
    assert {r[1].split("/id/")[1].split("/")[0] for r in by_source} == {"shirt", "fig4", "fig5", "fig6", "fig8"}


def table(result):
    return sorted(tuple(compact(t) for t in row) for row in result.rows)


def test_library_kb_classes_hulls_and_summary(lib):
    """Exact rows over the classified library KB (HermiT, isLyingOn from geometry, summary graph)."""
    assert table(run_query(lib, "class-counts", {})) == [
        ("g:Dress", "2"), ("g:Jacket", "2"), ("g:LowerGarment", "6"), ("g:OnePiece", "2"),
        ("g:Pullover", "2"), ("g:Shirt", "7"), ("g:Skirt", "1"), ("g:Trousers", "5"), ("g:UpperGarment", "9")]
    assert table(run_query(lib, "asserted-not-inferred", {})) == []
    assert table(run_query(lib, "garments-missing-anchor", {})) == []
    assert table(run_query(lib, "garments-of-class", {"class": "g:Jacket"})) == [
        ("g:Jacket", "id:jacket/jacket", "jacket"), ("g:Jacket", "id:sleeves/jacket", "jacket")]
    collars = ["fig4/shirt", "fig5/shirt", "fig6/shirt", "fig8/shirt", "jacket/jacket", "shirt/shirt",
               "sleeves/jacket"]
    assert table(run_query(lib, "garments-on-hull", {"hull": "g:neck"})) == [
        ("g:neck", f"id:{c}", "1") for c in collars]
    assert table(run_query(lib, "patterns-on-hull", {"hull": "g:neck"})) == [
        ("g:neck", f"id:{c}/collar", f"id:{c}") for c in collars]
    assert table(run_query(lib, "garments-min-patterns", {"n": "8"})) == [
        ("id:jacket/jacket", "8", "8"), ("id:sleeves/jacket", "8", "8")]
    assert table(run_query(lib, "similar-garments", {"garment": "id:fig6/shirt"})) == [
        ("id:fig6/shirt", f"id:{c}", "4") for c in collars if c != "fig6/shirt"]


def test_library_kb_order_rows(lib):
    fronts = [f"id:fig6/pullover/{p}" for p in ("back", "front", "left_sleeve_back", "left_sleeve_front",
                                                 "right_sleeve_back", "right_sleeve_front")]
    assert table(run_query(lib, "layer-overrides", {})) == [
        ("id:outfit/fig6", "id:fig6/shirt/collar", "3", p, "2") for p in fronts]
    assert table(run_query(lib, "order-conflicts", {})) == [
        ("id:outfit/fig6", "contradiction", "id:fig6/shirt/collar", p) for p in fronts]


def test_paged_queries_take_limit_and_offset(lib):
    whole = table(run_query(lib, "garments-of-class", {"class": "g:Garment"}))
    assert len(whole) == 17
    pages = [rows(run_query(lib, "garments-of-class", {"class": "g:Garment", "limit": "5", "offset": str(k)}))
             for k in range(0, 20, 5)]
    assert [len(p) for p in pages] == [5, 5, 5, 2]
    assert sorted(compact(ox.NamedNode(r[1])) for p in pages for r in p) == [r[1] for r in whole]
    for bad, message in (({"limit": "-1"}, "must not be negative"), ({"offset": "x"}, "not an xsd:integer")):
        with pytest.raises(InputError, match=message):
            run_query(lib, "garments-of-class", {"class": "g:Garment", **bad})
    assert not any(p.name in ("limit", "offset") for p in load_query("class-counts").params)
