"""Import garment files and outfits into the store: parse and check everything, then write once.

Re-importing a source (a garment file's stem, an outfit's name) replaces what it stated before.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from pyoxigraph import NamedNode, Quad
from tqdm import tqdm

from kb.errors import InputError
from kb.extract import garment_file_quads, outfit_quads
from kb.garmentcode import parse_garment, read_json
from kb.library import library_garments, library_outfits
from kb.namespaces import ID, TYPE, Graphs, g, instance
from kb.outfit import parse_outfit
from kb.pattern import GarmentFile
from kb.store import GarmentStore

Enrich = Callable[[GarmentFile], list[Quad]]
"""A plug-in that derives more quads from each parsed garment file (the pipeline's geometry step
writes ``isLyingOn`` into ``graph/geometry`` this way). It may raise ``InputError``."""

LIBRARY = "library"
"""The path word that stands for every bundled garment and outfit."""


@dataclass
class ImportReport:
    """What one file put into the store."""

    file: str
    garments: list[str]
    patterns: int
    stitches: int


def import_paths(store: GarmentStore, paths: Iterable[str | Path],
                 enrich: Enrich | None = None, outline: bool = True) -> list[ImportReport]:
    """Import files, folders (recursive ``*.json``; other JSON files are skipped) or ``library``.

    All files are parsed (and enriched) first; on any error an ``InputError`` is raised and the store
    is unchanged. What an earlier import of the same sources wrote, enrichment included, is replaced.
    Without ``outline``, edges and seams stay in the files until needed (``kb.outline``).
    """
    reports, quads, sources, outfits = [], [], {}, set()
    for path, named in tqdm(_files(paths), desc="import", unit="file", disable=None, leave=False):
        data = read_json(path)
        if "pattern" in data:
            gf = parse_garment(data, path)
            source, new = gf.source, garment_file_quads(gf, outline) + (enrich(gf) if enrich else [])
            report = ImportReport(str(path), [x.name for x in gf.garments], len(gf.panels),
                                  len(gf.stitches))
        elif isinstance(data.get("seamantic"), dict) and "outfit" in data["seamantic"]:
            outfit = parse_outfit(data, path)
            gfs = outfit.garments.values()
            source, new = outfit.name, outfit_quads(outfit, outline)
            new += [q for gf in gfs for q in (enrich(gf) if enrich else [])]
            outfits.add(outfit.name)
            report = ImportReport(str(path), list(outfit.garments), sum(len(x.panels) for x in gfs),
                                  sum(len(x.stitches) for x in gfs))
        elif named:
            raise InputError(f"{path}: neither a garment specification ('pattern') nor an outfit "
                             f"('seamantic.outfit')")
        else:
            continue
        if source in sources:
            raise InputError(f"{path}: its name {source!r} is also that of {sources[source]}; "
                             f"rename one of them")
        sources[source] = path
        quads += new
        reports.append(report)
    store.remove(_stated_by(store, set(sources), outfits))
    store.add(quads)
    store.flush()
    return reports


def _files(paths: Iterable[str | Path]) -> list[tuple[Path, bool]]:
    """Files to read, each with whether it was named directly (then it must be importable)."""
    files, seen = [], set()
    for p in paths:
        if str(p) == LIBRARY:
            found = [(f, True) for f in [*library_garments().values(), *library_outfits().values()]]
        elif Path(p).is_dir():
            found = [(f, False) for f in sorted(Path(p).rglob("*.json"))]
        elif Path(p).is_file():
            found = [(Path(p), True)]
        else:
            raise InputError(f"{p}: no such file or folder")
        for f, named in found:
            if f.resolve() not in seen:
                seen.add(f.resolve())
                files.append((f, named))
    return files


def _source(node: NamedNode) -> str | None:
    """The ``<source>`` path segment of an instance IRI ``id/<source>/...``."""
    value = node.value
    return value[len(ID):].split("/", 1)[0] if value.startswith(ID) else None


def _stated_by(store: GarmentStore, sources: set[str], outfits: set[str]) -> set[Quad]:
    """The quads that earlier imports of these sources wrote, found by walking the asserted graph from
    their garments and outfit nodes through nodes of the same source (quads touching them included),
    plus what enrichment derived about those nodes (``graph/geometry``)."""
    keys = {instance(s).value[len(ID):] for s in sources}
    roots = {q.subject for q in store.store.quads_for_pattern(None, TYPE, g("Garment"), Graphs.ASSERTED)
             if _source(q.subject) in keys}
    roots |= {instance("outfit", name) for name in outfits}
    prefixes = (tuple(f"{ID}{k}/" for k in keys)
                + tuple(f"{instance('outfit', name).value}/" for name in outfits))
    old, seen, todo = set(), set(roots), list(roots)
    while todo:
        node = todo.pop()
        for q in [*store.store.quads_for_pattern(node, None, None, Graphs.ASSERTED),
                  *store.store.quads_for_pattern(None, None, node, Graphs.ASSERTED)]:
            old.add(q)
            for other in (q.subject, q.object):
                if isinstance(other, NamedNode) and other not in seen and other.value.startswith(prefixes):
                    seen.add(other)
                    todo.append(other)
    for node in seen:
        old.update(store.store.quads_for_pattern(node, None, None, Graphs.GEOMETRY))
    return old
