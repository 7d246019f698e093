"""Injection strings as params: each is refused or bound as one harmless term, embedded and remote;
nothing is modified and no extra rows appear."""

import pyoxigraph as ox
import pytest
from kb_fixture import build_store, pushed
from kb_fixture import oxigraph_server as _server

from kb.errors import InputError
from kb.namespaces import Graphs, g, instance
from queries.endpoint import push, run_remote
from queries.runner import run_query

oxigraph_server = pytest.fixture(scope="module")(_server)

ATTACKS = [
    '"> } ; DROP ALL #',
    'x" } INSERT DATA { <urn:a> <urn:b> <urn:c> } #',
    "x' } INSERT DATA { <urn:a> <urn:b> <urn:c> } #",
    'http://a/x> } ; DROP ALL ; SELECT * WHERE { ?s ?p ?o #',
    "http://a/x>\n} UNION { ?class ?p ?o }\n#",
    "g:Dress\n} UNION { ?garment ?p ?class } #",
    "g:Dress . ?garment ?p ?class",
    "http://a/\\u003E } DROP ALL #",
    'x\\u0022 } INSERT DATA { <urn:a> <urn:b> <urn:c> } #',
    "x\\\\\" } DROP ALL #",
    'x""" } DROP ALL #',
    "http://a/{?class}",
    "g:Dress\u2028} DROP ALL #",
    "g:Dress\x00",
]


@pytest.fixture(scope="module")
def store():
    return build_store()


@pytest.fixture(scope="module")
def endpoint(oxigraph_server, store):
    return pushed(oxigraph_server, store)[0]


def remote_count(endpoint, tmp_path):
    count = tmp_path / "count.rq"
    count.write_text("SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }")
    return int(run_remote(endpoint, count, {}).rows[0][0].value)


@pytest.mark.parametrize("attack", ATTACKS)
def test_iri_param_refuses_injection(store, endpoint, attack, tmp_path):
    before, remote_before = store.count(), remote_count(endpoint, tmp_path)
    for run in (lambda: run_query(store, "garments-of-class", {"class": attack}),
                lambda: run_remote(endpoint, "garments-of-class", {"class": attack})):
        with pytest.raises(InputError, match="garments-of-class.*'class'"):
            run()
    assert store.count() == before and remote_count(endpoint, tmp_path) == remote_before


@pytest.mark.parametrize("attack", ATTACKS[:-1])
def test_string_param_is_one_literal(store, endpoint, attack, tmp_path):
    before, remote_before = store.count(), remote_count(endpoint, tmp_path)
    assert run_query(store, "garments-by-source", {"source": attack}).rows == []
    assert run_remote(endpoint, "garments-by-source", {"source": attack}).rows == []
    assert store.count() == before and remote_count(endpoint, tmp_path) == remote_before


def test_string_param_binds_exactly_the_given_value(endpoint, tmp_path):
    """A garment whose source file name is an attack string is found by exactly that string."""
    store = build_store()
    garment = instance("catalog", "odd")
    store.add([ox.Quad(garment, g("sourceFile"), ox.Literal(a), Graphs.ASSERTED) for a in ATTACKS[:-1]]
              + [ox.Quad(garment, ox.NamedNode("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
                         g("Garment"), Graphs.ASSERTED)])
    push(store, endpoint)
    for attack in ATTACKS[:-1]:
        for result in (run_query(store, "garments-by-source", {"source": attack}),
                       run_remote(endpoint, "garments-by-source", {"source": attack})):
            assert [(r[0].value, r[1]) for r in result.rows] == [(attack, garment)], repr(attack)


@pytest.mark.parametrize("attack", ["4 } DROP ALL #", "4)", "4\n", "0x10", "", "4 4"])
def test_integer_param_refuses_anything_but_digits(store, attack):
    with pytest.raises(InputError, match="not an xsd:integer"):
        run_query(store, "garments-min-patterns", {"n": attack})


def test_param_names_cannot_inject(store):
    with pytest.raises(InputError, match="unknown param"):
        run_query(store, "garments-of-class", {"class": "g:Dress", "x) { } DROP ALL #": "1"})
