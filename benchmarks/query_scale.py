"""The query library at scale: 1k, 10k and 100k garments in oxigraph, beside rdflib and owlready2.

Collections are copies of the bundled library garments and the 200 shared GarmentCode samples,
parsed by ``kb.garmentcode``. Each copy is written as N-Quads in the project's vocabulary:
garments, patterns (isPartOf/hasPart), seams with their two sides (the sewn edges only, not whole
outlines, to keep 100k garments within memory), one anchor per covered hull (2% of garments miss
one), ``isLyingOn`` in graph/geometry from the panel's label and name, and the reasoner's output
materialised as it would write it: garment classes (the sample's ``expected_class`` or the
library type, plus UpperGarment above Shirt/Pullover/Jacket) and pattern classes in
graph/inferred. One garment in 200 is dressed in a three-garment outfit whose graph/order holds
the default pattern order, one explicit override and the layers (every 50th outfit has a cycle).

    python benchmarks/query_scale.py [--sizes 1000,10000,100000] [--other-engines-upto 10000]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pyoxigraph as ox
import yaml

from kb.garmentcode import load_garment_file
from kb.library import library_garments
from kb.namespaces import GARMENT, ID, RDF, RDFS, XSD, Graphs
from kb.store import GarmentStore
from queries.endpoint import prologue, with_values
from queries.library import library
from queries.runner import run_query

SAMPLES = Path(__file__).resolve().parents[2] / "shared" / "data" / "garmentcode-samples"
TIMEOUT_S = 60.0
UPPER = {"Shirt", "Pullover", "Jacket"}
BOTTOM_CLASSES = {"Trousers": "legs", "Jumpsuit": "legs", "Skirt": "both", "Dress": "both"}


@dataclass
class Template:
    """One garment to copy: its file, class, panels with hull and pattern class, and seams."""

    path: str
    stem: str
    name: str
    classes: list[str]
    panels: dict[str, tuple[str, str]]
    seams: list[tuple[tuple[str, int], tuple[str, int]]]


def hull_of(panel: str, label: str | None, garment_class: str) -> tuple[str, str]:
    """(hull, pattern class) for a panel, from its label (body/leg/arm) or name, as geometry finds."""
    name = panel.lower()
    words = set(name.replace("-", "_").split("_"))
    side = "left" if words & {"left", "l"} or name.startswith("left") else "right"
    if label == "leg" or label is None and any(w in name for w in ("pant", "skirt", "leg")):
        if BOTTOM_CLASSES.get(garment_class) == "legs":
            return f"{side}Leg", "LegPattern"
        return "bothLegs", "LegPattern"
    if label == "arm" or "sleeve" in name or "cuff" in name:
        return f"{side}Arm", "Sleeve"
    if "collar" in name or "neck" in name:
        return "neck", "Collar"
    return "torso", "TorsoPattern"


def templates() -> list[Template]:
    files = [(p, None) for p in library_garments().values()]
    for folder in sorted(SAMPLES.iterdir()) if SAMPLES.is_dir() else []:
        labels = folder / "labels.yaml"
        if labels.is_file():
            spec = next(folder.glob("*_specification.json"))
            files.append((spec, yaml.safe_load(labels.read_text())["expected_class"]))
    out = []
    for path, expected in files:
        gf = load_garment_file(path)
        for garment in gf.garments:
            cls = expected or garment.type or "UpperGarment"
            classes = [cls] + (["UpperGarment"] if cls in UPPER else [])
            panels = {p: hull_of(p, gf.panels[p].label, cls) for p in garment.panels}
            seams = [(s.a, s.b) for s in gf.stitches if s.a[0] in panels]
            out.append(Template(str(gf.path), gf.source, garment.name, classes, panels, seams))
    return out


def _lines(t: Template, copy: int, anchored: bool) -> list[str]:
    """N-Quads of one copy of a template (its source is ``<stem>-c<copy>``)."""
    A, GEO, INF = (f"<{gr.value}>" for gr in (Graphs.ASSERTED, Graphs.GEOMETRY, Graphs.INFERRED))
    base = f"{ID}{t.stem}-c{copy}/{t.name}"
    gar, ty = f"<{base}>", f"<{RDF}type>"
    lines = [f'{gar} {ty} <{GARMENT}Garment> {A} .',
             f'{gar} <{RDFS}label> "{t.name}" {A} .',
             f'{gar} <{GARMENT}sourceFile> "{t.path}" {A} .']
    lines += [f"{gar} {ty} <{GARMENT}{c}> {INF} ." for c in t.classes]
    covered = set()
    for panel, (hull, pclass) in t.panels.items():
        p = f"<{base}/{panel}>"
        lines += [f"{p} {ty} <{GARMENT}ClothPattern> {A} .", f'{p} <{RDFS}label> "{panel}" {A} .',
                  f"{p} <{GARMENT}isPartOf> {gar} {A} .", f"{gar} <{GARMENT}hasPart> {p} {A} .",
                  f"{p} <{GARMENT}isLyingOn> <{GARMENT}{hull}> {GEO} .",
                  f"{p} {ty} <{GARMENT}{pclass}> {INF} ."]
        if hull not in covered and (anchored or covered):
            covered.add(hull)
            lines += [f"{p} <{GARMENT}hasAnchor> <{base}/{panel}/anchor> {A} .",
                      f"<{base}/{panel}/anchor> <{GARMENT}anchorSegment> <{GARMENT}{hull}> {A} ."]
    for k, sides in enumerate(t.seams):
        seam = f"<{ID}{t.stem}-c{copy}/seam/{k}>"
        lines.append(f"{seam} {ty} <{GARMENT}Seam> {A} .")
        for panel, index in sides:
            edge = f"<{base}/{panel}/edge/{index}>"
            lines += [f"{seam} <{GARMENT}seamSide> {edge} {A} .",
                      f"<{base}/{panel}> <{GARMENT}hasEdge> {edge} {A} .",
                      f'{edge} <{GARMENT}edgeIndex> "{index}"^^<{XSD}integer> {A} .']
    return lines


def _outfit_lines(k: int, garments: list[tuple[Template, int]]) -> list[str]:
    """An outfit of three garments, each over the previous, with pattern order and layers."""
    A, O = f"<{Graphs.ASSERTED.value}>", f"<{Graphs.ORDER.value}>"
    o = f"<{ID}outfit/o{k}>"
    bases = [f"{ID}{t.stem}-c{c}/{t.name}" for t, c in garments]
    lines = [f"{o} <{RDF}type> <{GARMENT}Outfit> {A} ."]
    lines += [f"{o} <{GARMENT}hasGarment> <{b}> {A} ." for b in bases]
    patterns = [[f"<{b}/{p}>" for p in t.panels] for b, (t, _) in zip(bases, garments)]
    pairs = {}
    for i in range(1, len(bases)):
        lines.append(f"<{bases[i]}> <{GARMENT}isDressedAfter> <{bases[i - 1]}> {A} .")
        pairs.update({(x, y): "default" for x in patterns[i] for y in patterns[i - 1]})
    collar, over = patterns[1][0], patterns[2][0]  # a pattern of the middle garment over the outer one
    pairs.pop((over, collar), None)
    pairs[(collar, over)] = "explicit"
    if k % 50 == 0:
        pairs[(patterns[0][0], patterns[2][-1])] = "explicit"
    for n, ((x, y), source) in enumerate(pairs.items()):
        node = f"<{ID}outfit/o{k}/order/{n}>"
        lines += [f"{x} <{GARMENT}isDressedAfterP> {y} {O} .", f"{node} <{RDF}type> <{GARMENT}PatternOrder> {O} .",
                  f"{node} <{GARMENT}afterPattern> {x} {O} .", f"{node} <{GARMENT}beforePattern> {y} {O} .",
                  f'{node} <{GARMENT}orderSource> "{source}" {O} .']
    layer = {p: i for i, ps in enumerate(patterns) for p in ps}
    layer[collar] = layer[over] + 1
    lines += [f'{p} <{GARMENT}layer> "{n}"^^<{XSD}integer> {O} .' for p, n in layer.items()]
    return lines


def collection(size: int, temps: list[Template]):
    """N-Quads chunks (bytes) of ``size`` garments, and the params the queries are run with."""
    chunk, in_outfit = [], []
    for i in range(size):
        t = temps[i % len(temps)]
        copy = i // len(temps)
        chunk += _lines(t, copy, anchored=i % 50 != 7)
        if i % 200 < 3 and len(t.panels) > 0:
            in_outfit.append((t, copy))
        if len(in_outfit) == 3:
            chunk += _outfit_lines(i // 200, in_outfit)
            in_outfit = []
        if len(chunk) > 200_000:
            yield ("\n".join(chunk) + "\n").encode()
            chunk = []
    yield ("\n".join(chunk) + "\n").encode()


def params_for(temps: list[Template]) -> dict[str, str]:
    shirt = next(t for t in temps if "UpperGarment" in t.classes and len(t.panels) > 3)
    return {"class": "g:Dress", "hull": "g:leftLeg", "outfit": "id:outfit/o0", "n": "20",
            "garment": f"{ID}{shirt.stem}-c0/{shirt.name}", "source": Path(temps[0].path).name}


def _timed(run, repeats: int, budget_s: float) -> list[float]:
    times = []
    while len(times) < repeats and (len(times) < 3 or sum(times) < budget_s):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return times


def _worker(engine: str, data: list[bytes], queries: dict[str, str], conn) -> None:
    """Load the data into rdflib or owlready2, then answer (name → times) for each request."""
    start = time.perf_counter()
    if engine == "rdflib":
        import rdflib
        ds = rdflib.Dataset(default_union=True)
        for part in data:
            ds.parse(data=part.decode(), format="nquads")
        run = lambda text: list(ds.query(text))  # noqa: E731
    else:
        import owlready2
        world = owlready2.World()
        for k, part in enumerate(data):
            world.get_ontology(f"http://bench/{k}").load(fileobj=_ntriples(part), format="ntriples")
        run = lambda text: list(world.sparql(text))  # noqa: E731
    conn.send(time.perf_counter() - start)
    while (name := conn.recv()) is not None:
        try:
            conn.send(_timed(lambda: run(queries[name]), 3, TIMEOUT_S))
        except Exception as exc:  # an engine that cannot parse or run the query
            conn.send(f"error: {type(exc).__name__}")


def _ntriples(part: bytes):
    """owlready2 reads triples only: the graph name is dropped (every query reads the union)."""
    import io
    rows = (line.rsplit(b" ", 2)[0] + b" ." for line in part.splitlines() if line)
    return io.BytesIO(b"\n".join(rows) + b"\n")


def other_engine(engine: str, data: list[bytes], queries: dict[str, str]) -> tuple[object, dict]:
    """Load time and per-query times (or "timeout"/"error") of one engine, each query bounded."""
    ctx = mp.get_context("fork")
    results, pending, load = {}, list(queries), "timeout"
    while pending:
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_worker, args=(engine, data, queries, child), daemon=True)
        proc.start()
        if not parent.poll(10 * TIMEOUT_S):
            proc.kill()
            return load, {q: "timeout" for q in pending} | results
        load = parent.recv()
        while pending:
            name = pending.pop(0)
            parent.send(name)
            if not parent.poll(TIMEOUT_S * 3 + 5):
                results[name] = "timeout"
                proc.kill()
                break
            results[name] = parent.recv()
        else:
            parent.send(None)
        proc.join(timeout=5)
    return load, results


def _ms(times) -> str:
    if isinstance(times, str):
        return times
    return f"{statistics.median(times) * 1000:.1f}"


def _p95(times: list[float]) -> float:
    ordered = sorted(times)
    return ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]


def peak_rss_mib() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, kids) / 1024


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1000,10000,100000", help="comma-separated garment counts")
    parser.add_argument("--other-engines-upto", type=int, default=10000,
                        help="run rdflib and owlready2 at sizes up to this (0: never)")
    parser.add_argument("--repeats", type=int, default=20, help="oxigraph runs per query")
    args = parser.parse_args(argv)
    temps = templates()
    params = params_for(temps)
    lib = library()
    print(f"{len(temps)} garment templates; params {params}", flush=True)
    rows, ok = [], True
    for size in (int(s) for s in args.sizes.split(",")):
        data = list(collection(size, temps))
        store = GarmentStore(None)
        start = time.perf_counter()
        for part in data:
            store.store.bulk_load(part, format=ox.RdfFormat.N_QUADS)
        load = time.perf_counter() - start
        quads = store.count()
        print(f"\n{size} garments: {quads} quads, oxigraph load {load:.1f} s", flush=True)
        ok &= size < 100_000 or load <= 60
        bound = {}
        for name, q in lib.items():
            values = {p.name: params[p.name] for p in q.params}
            bound[name] = prologue() + with_values(q.text, q.bind(values))
            times = _timed(lambda: run_query(store, name, values), args.repeats, 10.0)
            inline = _timed(lambda: list(store.query(bound[name])), args.repeats, 10.0)
            rows.append([size, name, statistics.median(times), _p95(times), _ms(inline)])
            ok &= size < 100_000 or (rows[-1][2] <= 0.1 and rows[-1][3] <= 0.5)
        others = {}
        if size <= args.other_engines_upto:
            for engine in ("rdflib", "owlready2"):
                others[engine] = other_engine(engine, data, bound)
                print(f"  {engine} load: {_ms([others[engine][0]]) if not isinstance(others[engine][0], str) else 'timeout'} ms",
                      flush=True)
        for row in rows:
            if row[0] == size:
                row += [_ms(others[e][1][row[1]]) if e in others else "-" for e in ("rdflib", "owlready2")]
        del store, data
    print("\noxigraph: params through substitutions (median, p95); oxigraph VALUES: the same params as a "
          "VALUES block in the WHERE group (median); rdflib, owlready2: VALUES block (median of 3)")
    print(f"{'size':>7}  {'query':<24} {'oxigraph ms':>12} {'p95 ms':>8} {'VALUES ms':>10} {'rdflib ms':>10} "
          f"{'owlready2 ms':>12}")
    for size, name, med, p95, values_ms, rdf, owl in rows:
        print(f"{size:>7}  {name:<24} {med * 1000:>12.1f} {p95 * 1000:>8.1f} {values_ms:>10} {rdf:>10} {owl:>12}")
    print(f"\npeak RSS {peak_rss_mib():.0f} MiB (this process and its engine workers)")
    measured = any(r[0] >= 100_000 for r in rows)
    print("100k targets (load <= 60 s, median <= 100 ms, p95 <= 500 ms):",
          ("met" if ok else "NOT met") if measured else "not measured (no 100k size run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
