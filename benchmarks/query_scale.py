"""The query library at scale: 1k, 10k and 100k garments in oxigraph, beside rdflib and owlready2.

Collections are copies of templates: the bundled library garments and outfits and the 200 shared
GarmentCode samples, imported with geometry (``isLyingOn``), classified by HermiT and ordered once
(``seamantic.pipeline.import_with_geometry``, ``reasoning.classify``, ``reasoning.order``). A template
is what ``seamantic import --no-outline`` writes for the file (``kb.extract.garment_file_quads`` /
``outfit_quads`` without the edges and seams, which ``garment-seams`` loads from the garment's file on
demand, ``kb.outline``), less what no library query reads (``DROPPED``: ``owl:NamedIndividual``,
anchor coordinates, sewing pairs, vertex counts), with its geometry, inferred and order quads; a copy
is the template's N-Quads with its IRIs renamed to a new source. The summary graph is then computed
over the whole collection (``reasoning.summary.summarise``) and timed apart.

    python benchmarks/query_scale.py [--sizes 1000,10000,100000] [--other-engines-upto 10000]
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing as mp
import resource
import statistics
import sys
import time
from pathlib import Path

import pyoxigraph as ox

from kb.extract import garment_file_quads, outfit_quads
from kb.garmentcode import load_garment_file
from kb.library import library_garments, library_outfits
from kb.namespaces import ID, OWL, TYPE, Graphs, g
from kb.outfit import load_outfit_file
from kb.store import GarmentStore
from queries.endpoint import prologue, with_values
from queries.library import library
from queries.runner import prepare, run_query
from reasoning.classify import classify
from reasoning.order import compute_order
from reasoning.summary import summarise
from seamantic.pipeline import import_with_geometry

SAMPLES = Path(__file__).resolve().parents[2] / "shared" / "data" / "garmentcode-samples"
TIMEOUT_S = 60.0
DROPPED = {g(p) for p in ("vertexCount", "anchorU", "anchorV", "upU", "upV", "isDirectlySewedWith",
                          "isSewedWith")}
"""Predicates no library query (nor the summary) reads; with owl:NamedIndividual declarations they
are left out of the copies."""
INDIVIDUAL = ox.NamedNode(OWL + "NamedIndividual")


def _kept(q: ox.Quad) -> bool:
    return q.predicate not in DROPPED and not (q.predicate == TYPE and q.object == INDIVIDUAL)


@dataclasses.dataclass
class Template:
    """A garment file or an outfit: its N-Quads (asserted, less ``DROPPED``, then its derived quads)
    and the IRI prefixes to rename in a copy (``{}`` stands for the source)."""

    source: str
    garments: int
    text: str
    prefixes: tuple[str, ...]

    def copy(self, k: int) -> bytes:
        """N-Quads of copy ``k``: the template's IRIs under the source ``<source>-c<k>``."""
        text, new = self.text, f"{self.source}-c{k}"
        for prefix in self.prefixes:
            text = text.replace(prefix.format(self.source), prefix.format(new))
        return text.encode()


def templates() -> tuple[list[Template], float]:
    """The templates, built once into a store with geometry, classes and order; and the seconds it took."""
    start = time.perf_counter()
    store = GarmentStore(None)
    samples = sorted(SAMPLES.glob("*/*_specification.json"))
    import_with_geometry(store, ["library", *samples])
    classify(store)
    compute_order(store)
    derived = {}
    for graph in (Graphs.GEOMETRY, Graphs.INFERRED, Graphs.ORDER):
        for q in store.store.quads_for_pattern(None, None, None, graph):
            if q.predicate in DROPPED:
                continue
            rest = q.subject.value[len(ID):].split("/")
            key = rest[1] if rest[0] == "outfit" else rest[0]
            derived.setdefault(key, []).append(q)
    out = []
    for path in [*library_garments().values(), *samples]:
        gf = load_garment_file(path)
        text = _nquads([q for q in garment_file_quads(gf, outline=False) if _kept(q)]
                       + derived.get(gf.source, []))
        out.append(Template(gf.source, len(gf.garments), text, (f"{ID}{{}}/",)))
    for path in library_outfits().values():
        o = load_outfit_file(path)
        text = _nquads([q for q in outfit_quads(o, outline=False) if _kept(q)] + derived.get(o.name, []))
        out.append(Template(o.name, len(o.garments), text,
                            (f"{ID}{{}}/", f"{ID}outfit/{{}}/", f"{ID}outfit/{{}}>", '"{}"')))
    return out, time.perf_counter() - start


def _nquads(quads: list[ox.Quad]) -> str:
    return ox.serialize(quads, format=ox.RdfFormat.N_QUADS).decode()


def collection(size: int, temps: list[Template]):
    """N-Quads chunks (bytes) of about ``size`` garments: the templates' copies in turn."""
    chunk, garments, k = [], 0, 0
    while garments < size:
        t = temps[k % len(temps)]
        chunk.append(t.copy(k // len(temps)))
        garments += t.garments
        k += 1
        if len(chunk) >= 2000:
            yield b"".join(chunk)
            chunk = []
    yield b"".join(chunk)


def params_for() -> dict[str, str]:
    return {"class": "g:Dress", "hull": "g:leftLeg", "outfit": "id:outfit/fig6-c0", "n": "20",
            "garment": "id:shirt-c0/shirt", "source": "shirt.json"}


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
    temps, built = templates()
    params, lib = params_for(), library()
    print(f"{len(temps)} templates imported with geometry, classified (HermiT) and ordered once in "
          f"{built:.1f} s; copies reuse their inferred, geometry and order quads; params {params}", flush=True)
    rows, ok = [], True
    for size in (int(s) for s in args.sizes.split(",")):
        store, keep, load, made = GarmentStore(None), [], 0.0, time.perf_counter()
        for part in collection(size, temps):
            start = time.perf_counter()
            store.store.bulk_load(part, format=ox.RdfFormat.N_QUADS)
            load += time.perf_counter() - start
            if size <= args.other_engines_upto:
                keep.append(part)
        made = time.perf_counter() - made - load
        start = time.perf_counter()
        summary = summarise(store)
        summarised = time.perf_counter() - start
        garments = sum(1 for _ in store.store.quads_for_pattern(None, TYPE, g("Garment"), Graphs.ASSERTED))
        print(f"\n{size} garments ({garments}): {len(store.store)} quads, oxigraph bulk load {load:.1f} s "
              f"(writing the copies {made:.1f} s), summary {summary} triples in {summarised:.1f} s", flush=True)
        ok &= size < 100_000 or load <= 60
        bound = {}
        for name, q in lib.items():
            values = {p.name: params[p.name] for p in q.params if p.default is None}
            query, terms, _ = prepare(name, values, False)
            bound[name] = prologue() + with_values(query.text, terms)
            start = time.perf_counter()
            answer = len(run_query(store, name, values).rows)
            first = time.perf_counter() - start
            times = _timed(lambda: run_query(store, name, values), args.repeats, 10.0)
            subs = _timed(lambda: list(store.query(query.text, terms)), args.repeats, 10.0)
            rows.append([size, name, answer, first, statistics.median(times), _p95(times), _ms(subs)])
            ok &= size < 100_000 or (rows[-1][4] <= 0.1 and rows[-1][5] <= 0.5)
        others = {}
        if keep:
            for engine in ("rdflib", "owlready2"):
                others[engine] = other_engine(engine, keep, bound)
                load_s = others[engine][0]
                print(f"  {engine} load: {load_s if isinstance(load_s, str) else f'{load_s:.1f} s'}", flush=True)
        for row in rows:
            if row[0] == size:
                row += [_ms(others[e][1][row[1]]) if e in others else "-" for e in ("rdflib", "owlready2")]
        store = keep = None  # free the collection before the next size
    print("\noxigraph: the runner (params as a VALUES block first in the WHERE group; first run, then "
          "median and p95 of the repeats; garment-seams' first run loads the garment's outline from its "
          "file); substitutions: the same params through pyoxigraph's substitutions (median); rdflib, "
          "owlready2: VALUES block (median of 3); pages of 100 rows")
    print(f"{'size':>7}  {'query':<24} {'rows':>5} {'first ms':>9} {'oxigraph ms':>12} {'p95 ms':>8} "
          f"{'subst. ms':>10} {'rdflib ms':>10} {'owlready2 ms':>12}")
    for size, name, n, first, med, p95, subs_ms, rdf, owl in rows:
        print(f"{size:>7}  {name:<24} {n:>5} {first * 1000:>9.1f} {med * 1000:>12.1f} {p95 * 1000:>8.1f} "
              f"{subs_ms:>10} {rdf:>10} {owl:>12}")
    print(f"\npeak RSS {peak_rss_mib():.0f} MiB (this process and its engine workers)")
    measured = any(r[0] >= 100_000 for r in rows)
    print("100k targets (load <= 60 s, median <= 100 ms, p95 <= 500 ms):",
          ("met" if ok else "NOT met") if measured else "not measured (no 100k size run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
