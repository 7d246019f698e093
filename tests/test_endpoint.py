"""The library over a real ``oxigraph serve``: push the KB, then every query remote equals embedded."""

import json

import pytest
from kb_fixture import LIBRARY_PARAMS, SAMPLE_PARAMS, build_store, library_store, pushed
from kb_fixture import oxigraph_server as _server

from kb.errors import InputError
from kb.namespaces import Graphs
from queries.endpoint import Endpoint, push, run_remote
from queries.library import library
from queries.runner import run_query
from seamantic.cli import main

oxigraph_server = pytest.fixture(scope="module")(_server)


@pytest.fixture(scope="module")
def store():
    return build_store()


@pytest.fixture(scope="module")
def endpoint(oxigraph_server, store):
    ep, sent = pushed(oxigraph_server, store)
    assert sent[Graphs.ASSERTED.value] == store.count(Graphs.ASSERTED) > 0
    assert sent[Graphs.ORDER.value] == store.count(Graphs.ORDER) > 0
    return ep


def as_strings(result):
    return [tuple("" if t is None else str(t) for t in row) for row in result.rows]


def test_endpoint_urls():
    ep = Endpoint.at("http://127.0.0.1:7878/")
    assert (ep.query_url, ep.update_url, ep.gsp_url) == (
        "http://127.0.0.1:7878/query", "http://127.0.0.1:7878/update", "http://127.0.0.1:7878/store")
    assert Endpoint.at("http://h/ds/sparql", gsp="http://h/ds/data").gsp_url == "http://h/ds/data"
    with pytest.raises(InputError, match="not an http"):
        Endpoint.at("file:///etc/passwd")


def test_push_replaces_graphs(endpoint, store, tmp_path):
    again = push(store, endpoint)
    count = tmp_path / "count.rq"
    count.write_text("SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } FILTER (?g != g:scratch) }")
    assert int(run_remote(endpoint, count, {}).rows[0][0].value) == sum(again.values()) == store.count()


def test_every_query_remote_equals_embedded(endpoint, store):
    for name, q in library().items():
        params = {p.name: SAMPLE_PARAMS[p.name] for p in q.params}
        here, there = run_query(store, name, params), run_remote(endpoint, name, params)
        assert here.variables == there.variables, name
        assert here.rows, name
        if "ORDER BY" in q.text:
            assert as_strings(here) == as_strings(there), name
        else:
            assert set(as_strings(here)) == set(as_strings(there)), name


def test_library_kb_remote_equals_embedded(oxigraph_server, tmp_path):
    """The library KB pushed to the emptied server: every query agrees."""
    lib = library_store()
    ep = Endpoint.at(oxigraph_server)
    ep.update("DROP ALL")
    push(lib, ep)
    answered = 0
    for name, q in library().items():
        params = {p.name: LIBRARY_PARAMS[p.name] for p in q.params}
        here, there = run_query(lib, name, params), run_remote(ep, name, params)
        ordered = "ORDER BY" in q.text
        assert (as_strings(here) if ordered else set(as_strings(here))) == (
            as_strings(there) if ordered else set(as_strings(there))), name
        answered += bool(here.rows)
    assert answered >= 10


def test_remote_updates_refused_unless_allowed(endpoint, tmp_path):
    update = tmp_path / "insert.rq"
    update.write_text("INSERT DATA { GRAPH g:scratch { g:a g:b g:c } }")
    with pytest.raises(InputError, match="refused"):
        run_remote(endpoint, update, {})
    run_remote(endpoint, update, {}, allow_update=True)
    ask = tmp_path / "ask.rq"
    ask.write_text("ASK { GRAPH g:scratch { g:a g:b g:c } }")
    assert run_remote(endpoint, ask, {}).boolean is True
    update.write_text("DROP GRAPH g:scratch")
    run_remote(endpoint, update, {}, allow_update=True)
    assert run_remote(endpoint, ask, {}).boolean is False


def test_cli_push_and_remote_query(oxigraph_server, tmp_path, capsys):
    build_store(tmp_path / "kb").flush()
    assert main(["push", "--endpoint", oxigraph_server, "--store", str(tmp_path / "kb"), "--json"]) == 0
    assert Graphs.INFERRED.value in json.loads(capsys.readouterr().out)
    assert main(["query", "garments-of-class", "--endpoint", oxigraph_server + "/query",
                 "--param", "class=g:Trousers", "--format", "csv"]) == 0
    assert capsys.readouterr().out.splitlines()[1].endswith(",trousers")


def test_unreachable_endpoint_is_input_error():
    with pytest.raises(InputError, match="cannot reach"):
        run_remote(Endpoint.at("http://127.0.0.1:1"), "class-counts", {})
