"""Outlines left in their files at import (``seamantic import --no-outline``): loaded on demand by the
queries that read them and by validation, under the IRIs a full import gives them; a missing or
changed file is one clear error, exit 2, and the store stays as it was."""

import json

import pytest

from kb.errors import InputError
from kb.importer import import_paths
from kb.library import library_garments
from kb.namespaces import Graphs, g
from kb.store import GarmentStore
from queries.library import parse_query_file
from queries.runner import run_query
from reasoning.validate import validate
from seamantic.cli import main


def asserted(store):
    return set(store.store.quads_for_pattern(None, None, None, Graphs.ASSERTED))


def typed(store, cls):
    return sum(1 for q in asserted(store) if q.object == g(cls))


@pytest.fixture()
def stores():
    full, lean = GarmentStore(None), GarmentStore(None)
    import_paths(full, ["library"])
    import_paths(lean, ["library"], outline=False)
    return full, lean


def test_seams_are_read_from_the_file_when_a_query_needs_them(stores):
    full, lean = stores
    assert typed(lean, "Seam") == typed(lean, "Edge") == 0 < typed(full, "Seam")
    assert len(asserted(lean)) < 0.4 * len(asserted(full))
    for garment in ("id:fig6/shirt", "id:shirt/shirt", "id:jacket/jacket"):
        assert run_query(lean, "garment-seams", {"garment": garment}).rows == \
            run_query(full, "garment-seams", {"garment": garment}).rows != []
    stitches = {n: len(json.loads(library_garments()[n].read_text())["pattern"]["stitches"])
                for n in ("shirt", "jacket")}
    assert typed(lean, "Seam") == 2 * stitches["shirt"] + stitches["jacket"]
    assert asserted(lean) < asserted(full)


def test_validation_loads_every_outline_first(stores):
    full, lean = stores
    assert validate(lean).conforms == validate(full).conforms
    assert asserted(lean) == asserted(full)


def test_outline_header_must_name_an_iri_param(tmp_path):
    bad = tmp_path / "bad.rq"
    bad.write_text("# param n: xsd:integer — a number\n# outline: n\nSELECT * WHERE { ?s ?p ?o }\n")
    with pytest.raises(InputError, match="bad.rq: '# outline: n' must name one of its IRI params"):
        parse_query_file(bad)


def count(path):
    store = GarmentStore(path)
    return len(store.store)


def test_cli_missing_or_changed_file_is_one_clear_error(tmp_path, capsys):
    spec = json.loads(library_garments()["shirt"].read_text())
    source, kb = tmp_path / "shirt.json", str(tmp_path / "kb")
    source.write_text(json.dumps(spec))
    assert main(["import", "--no-outline", "--store", kb, str(source)]) == 0
    query = ["query", "garment-seams", "--store", kb, "--param", "garment=id:shirt/shirt", "--json"]
    capsys.readouterr()
    assert main(query) == 0
    seams = json.loads(capsys.readouterr().out)["results"]["bindings"]
    assert len(seams) == len(spec["pattern"]["stitches"])

    assert main(["import", "--no-outline", "--store", kb, str(source)]) == 0
    before = count(kb)
    source.unlink()
    capsys.readouterr()
    assert main(query) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(source) in err and "outline is not in the store" in err
    assert count(kb) == before

    panel = next(iter(spec["pattern"]["panels"]))
    source.write_text(json.dumps(spec).replace(f'"{panel}"', '"renamed"'))
    assert main(query) == 2
    err = capsys.readouterr().err.strip()
    assert str(source) in err and f"no panel {panel!r}" in err and "import it again" in err
    assert count(kb) == before
