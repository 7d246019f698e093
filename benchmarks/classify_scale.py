"""Benchmark: classify 1k / 10k / 100k garments; the monolithic owlready2 HermiT run beside it up to 2k.

Garments vary the shared GarmentCode samples (../shared/data/garmentcode-samples) and the library
garments (kb/library/garments): each one takes a
sample's expected class and panel count, with the panel count varied, and spreads its panels over a
hull profile of that class (isLyingOn will come from geometry later). Prints, per size: store load
time, the project's time, the monolithic time, their ratio, whether the results are identical, and the
peak RSS of this process and its child JVMs (psutil) while it classifies, the store included.
The monolithic run (classes only: HermiT without property values) is skipped where a probe on 25
and 50 garments extrapolates it beyond ``--monolithic-budget``. Target: 100k garments within 60 s.

    python benchmarks/classify_scale.py [--sizes 1000 10000 100000] [--monolithic-max 2000]
"""

from __future__ import annotations

import argparse
import json
import math
import random
import threading
import time
from pathlib import Path

import psutil
import pyoxigraph as ox
import yaml

from kb.library import library_garments
from kb.namespaces import GARMENT, ID, RDF, RDFS, Graphs
from kb.store import GarmentStore
from reasoning.classify import classify

SAMPLES = Path(__file__).resolve().parents[2] / "shared" / "data" / "garmentcode-samples"
PROFILES = {  # class → (required hulls, hulls extra panels go to)
    "Trousers": (["leftLeg", "rightLeg"], ["leftLeg", "rightLeg", "bothLegs", None]),
    "Skirt": (["bothLegs"], ["bothLegs"]),
    "Dress": (["torso", "bothLegs"], ["torso", "bothLegs", "leftArm", "rightArm", "neck"]),
    "Jumpsuit": (["torso", "leftLeg", "rightLeg"], ["torso", "leftLeg", "rightLeg", "leftArm", "rightArm"]),
    "UpperGarment": (["torso"], ["torso", "leftArm", "rightArm", "neck"]),
}


LIBRARY_CLASS = {"dress": "Dress", "jacket": "UpperGarment", "pullover": "UpperGarment", "shirt": "UpperGarment",
                 "skirt": "Skirt", "trousers": "Trousers"}


def templates() -> list[tuple[str, str, int]]:
    """(name, expected class, panel count) of each shared sample and each library garment."""
    out = []
    for folder in sorted(p for p in SAMPLES.iterdir() if p.is_dir()):
        label = yaml.safe_load((folder / "labels.yaml").read_text())
        spec = json.loads((folder / f"{folder.name}_specification.json").read_text())
        out.append((folder.name, label["expected_class"], len(spec["pattern"]["panels"])))
    for name, path in library_garments().items():
        out.append((name, LIBRARY_CLASS[name], len(json.loads(path.read_text())["pattern"]["panels"])))
    return out


def synthetic_store(n: int, seed: int = 1, chunk: int = 10_000) -> GarmentStore:
    """An in-memory store with ``n`` garments, bulk-loaded as N-Quads ``chunk`` garments at a time.

    Each garment copies a template's class and panel count (varied by -2..+1), spreads its panels
    over a hull profile of that class, and sews them in a chain (one seam group, as in the files).
    """
    rng = random.Random(seed)
    base = templates()
    store = GarmentStore(None)
    asserted, geometry = f"<{Graphs.ASSERTED.value}>", f"<{Graphs.GEOMETRY.value}>"
    for first in range(0, n, chunk):
        lines = []
        for k in range(first, min(n, first + chunk)):
            name, cls, panels = rng.choice(base)
            required, extra = PROFILES[cls]
            hulls = required + [rng.choice(extra) for _ in range(max(0, panels + rng.randint(-2, 1) - len(required)))]
            gi = f"<{ID}bench/{name}-{k}>"
            lines += [f"{gi} <{RDF}type> <{GARMENT}Garment> {asserted} .", f'{gi} <{RDFS}label> "{name}-{k}" {asserted} .']
            pis = [f"<{ID}bench/{name}-{k}/p{i}>" for i in range(len(hulls))]
            for i, (pi, hull) in enumerate(zip(pis, hulls)):
                lines += [f"{pi} <{RDF}type> <{GARMENT}ClothPattern> {asserted} .",
                          f"{gi} <{GARMENT}hasPart> {pi} {asserted} .", f"{pi} <{GARMENT}isPartOf> {gi} {asserted} .",
                          f'{pi} <{RDFS}label> "panel_{i}" {asserted} .']
                if hull:
                    lines.append(f"{pi} <{GARMENT}isLyingOn> <{GARMENT}{hull}> {geometry} .")
            for a, b in zip(pis, pis[1:]):
                lines += [f"{a} <{GARMENT}isDirectlySewedWith> {b} {asserted} .",
                          f"{b} <{GARMENT}isDirectlySewedWith> {a} {asserted} ."]
        store.store.bulk_load(("\n".join(lines) + "\n").encode(), format=ox.RdfFormat.N_QUADS)
    return store


class PeakRSS:
    """Peak resident memory (bytes) of this process plus all its children, sampled every 50 ms."""

    def __enter__(self):
        self.peak, self._stop = 0, threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def _run(self):
        me = psutil.Process()
        while not self._stop.wait(0.05):
            total = 0
            for p in [me, *me.children(recursive=True)]:
                try:
                    total += p.memory_info().rss
                except psutil.Error:
                    pass
            self.peak = max(self.peak, total)

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def monolithic_probe(n: int = 50) -> tuple[float, float]:
    """Seconds of one monolithic HermiT run over ``n`` garments, and the exponent of its growth
    (measured between ``n/2`` and ``n``) to extrapolate the sizes it is skipped for."""
    times = []
    for size in (n // 2, n):
        store = synthetic_store(size, seed=2)
        t = time.perf_counter()
        classify(store, "hermit", modules="whole", property_values=False)
        times.append(time.perf_counter() - t)
    return times[1], max(1.0, math.log(times[1] / times[0], 2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--monolithic-max", type=int, default=2000)
    parser.add_argument("--monolithic-budget", type=float, default=300.0, help="seconds one monolithic run may take")
    args = parser.parse_args()
    probe, power = monolithic_probe()
    print(f"monolithic probe: 50 garments {probe:.1f} s, time grows as n^{power:.1f}")
    print(f"{'garments':>9} {'load s':>7} {'project s':>10} {'monolithic s':>24} {'ratio':>7} {'identical':>10} {'peak RSS':>9}")
    for n in args.sizes:
        t = time.perf_counter()
        store = synthetic_store(n)
        load = time.perf_counter() - t
        with PeakRSS() as rss:  # the store's memory included, its construction not
            t = time.perf_counter()
            fast = classify(store, "hermit")
            project = time.perf_counter() - t
        estimate = probe * (n / 50) ** power
        mono, same = f"skipped (>{estimate:.0f} s est.)", "-"
        ratio = f">{estimate / project:.0f}x"
        if n <= args.monolithic_max and estimate <= args.monolithic_budget:
            t = time.perf_counter()
            whole = classify(store, "hermit", modules="whole", property_values=False)
            seconds = time.perf_counter() - t
            mono, ratio = f"{seconds:.1f}", f"{seconds / project:.1f}x"
            same = "yes" if whole.garments == fast.garments and whole.patterns == fast.patterns else "no"
        print(f"{n:>9} {load:>7.1f} {project:>10.1f} {mono:>24} {ratio:>7} {same:>10} {rss.peak / 2**30:>5.2f} GiB",
              flush=True)
        del store, fast


if __name__ == "__main__":
    main()
