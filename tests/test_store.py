"""The store after import: named graphs kept apart, idempotent re-import, persistence on disk."""

import json
import subprocess
import sys
from pathlib import Path

import pyoxigraph as ox

from kb.extract import garment_file_quads
from kb.garmentcode import load_garment_file
from kb.importer import import_paths
from kb.namespaces import ID, Graphs, instance
from kb.store import GarmentStore

SKIRT = "gpg/skirt_2_panels.json"
SHIRT = "garmentcode/shirt_mean_specification.json"


def quads(store: GarmentStore) -> set:
    return set(store.store)


def asserted(store: GarmentStore) -> set:
    return set(store.store.quads_for_pattern(None, None, None, Graphs.ASSERTED))


def test_named_graphs_are_separate(shared_data):
    store = GarmentStore(None)
    tbox = set(store.graph_triples(Graphs.TBOX))
    import_paths(store, [shared_data / SKIRT, shared_data / SHIRT])
    expected = {q for f in (SKIRT, SHIRT) for q in garment_file_quads(load_garment_file(shared_data / f))}
    assert asserted(store) == expected
    assert set(store.graph_triples(Graphs.TBOX)) == tbox
    assert not any(t.subject.value.startswith(ID) for t in tbox)
    for graph in (Graphs.GEOMETRY, Graphs.INFERRED, Graphs.ORDER):
        assert store.count(graph) == 0
    assert store.count(ox.DefaultGraph()) == 0
    assert store.count() == len(tbox) + len(expected)


def test_reimport_is_idempotent(shared_data, tmp_path):
    store = GarmentStore(None)
    import_paths(store, [shared_data / SKIRT, shared_data / SHIRT])
    before = quads(store)
    import_paths(store, [shared_data / SHIRT, shared_data / SKIRT])
    assert quads(store) == before


def test_reimport_replaces_a_changed_file(shared_data, tmp_path):
    raw = json.loads((shared_data / SKIRT).read_text())
    path = tmp_path / "skirt.json"
    path.write_text(json.dumps(raw))
    store = GarmentStore(None)
    import_paths(store, [path, shared_data / SHIRT])
    raw["pattern"]["panels"]["front_renamed"] = raw["pattern"]["panels"].pop("front")
    raw["pattern"]["panel_order"] = ["back", "front_renamed"]
    for stitch in raw["pattern"]["stitches"]:
        for side in stitch[:2]:
            side["panel"] = side["panel"].replace("front", "front_renamed")
    raw["pattern"]["stitches"].pop()
    path.write_text(json.dumps(raw))
    import_paths(store, [path])
    fresh = GarmentStore(None)
    import_paths(fresh, [path, shared_data / SHIRT])
    assert asserted(store) == asserted(fresh)
    old = instance("skirt", "skirt", "front")
    assert not list(store.store.quads_for_pattern(old, None, None))
    assert not list(store.store.quads_for_pattern(None, None, old))


def test_outfit_reimport_is_idempotent():
    store = GarmentStore(None)
    import_paths(store, ["library"])
    before = quads(store)
    import_paths(store, ["library"])
    assert quads(store) == before


def test_store_persists_across_opens(shared_data, tmp_path):
    path = tmp_path / "store"
    done = subprocess.run([sys.executable, "-m", "seamantic", "import", str(shared_data / SKIRT),
                           "--store", str(path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    store = GarmentStore(path)
    expected = set(garment_file_quads(load_garment_file(shared_data / SKIRT)))
    assert asserted(store) == expected
    import_paths(store, [shared_data / SHIRT])
    total = store.count()
    del store
    reopened = GarmentStore(Path(path))
    assert reopened.count() == total
    assert reopened.count(Graphs.TBOX) > 0
