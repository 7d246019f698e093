"""Benchmark: classify 1k / 10k / 100k garments; the monolithic owlready2 HermiT run beside it up to 2k.

Garments vary the shared GarmentCode samples (../shared/data/garmentcode-samples): each one takes a
sample's expected class and panel count, with the panel count varied, and spreads its panels over a
hull profile of that class (isLyingOn will come from geometry later). Prints, per size: store load
time, the project's time, the monolithic time, their ratio, whether the results are identical, and the
peak RSS of this process and its child JVMs (psutil). Target: 100k garments within 60 s.

    python benchmarks/classify_scale.py [--sizes 1000 10000 100000] [--monolithic-max 2000]
"""

from __future__ import annotations

import argparse
import json
import random
import threading
import time
from pathlib import Path

import psutil
import pyoxigraph as ox
import yaml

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


def samples() -> list[tuple[str, str, int]]:
    """(name, expected class, panel count) of each shared sample."""
    out = []
    for folder in sorted(p for p in SAMPLES.iterdir() if p.is_dir()):
        label = yaml.safe_load((folder / "labels.yaml").read_text())
        spec = json.loads((folder / f"{folder.name}_specification.json").read_text())
        out.append((folder.name, label["expected_class"], len(spec["pattern"]["panels"])))
    return out


def synthetic_store(n: int, seed: int = 1) -> GarmentStore:
    """An in-memory store with ``n`` garments, bulk-loaded as N-Quads."""
    rng = random.Random(seed)
    base = samples()
    lines = []
    asserted, geometry = f"<{Graphs.ASSERTED.value}>", f"<{Graphs.GEOMETRY.value}>"
    for k in range(n):
        name, cls, panels = rng.choice(base)
        required, extra = PROFILES[cls]
        hulls = required + [rng.choice(extra) for _ in range(max(0, panels + rng.randint(-2, 1) - len(required)))]
        gi = f"<{ID}bench/{name}-{k}>"
        lines += [f"{gi} <{RDF}type> <{GARMENT}Garment> {asserted} .", f'{gi} <{RDFS}label> "{name}-{k}" {asserted} .']
        pis = [f"<{ID}bench/{name}-{k}/p{i}>" for i in range(len(hulls))]
        for i, (pi, hull) in enumerate(zip(pis, hulls)):
            lines += [f"{pi} <{RDF}type> <{GARMENT}ClothPattern> {asserted} .", f"{gi} <{GARMENT}hasPart> {pi} {asserted} .",
                      f'{pi} <{RDFS}label> "panel_{i}" {asserted} .']
            if hull:
                lines.append(f"{pi} <{GARMENT}isLyingOn> <{GARMENT}{hull}> {geometry} .")
        for a, b in zip(pis, pis[1:]):
            lines += [f"{a} <{GARMENT}isDirectlySewedWith> {b} {asserted} .",
                      f"{b} <{GARMENT}isDirectlySewedWith> {a} {asserted} ."]
    store = GarmentStore(None)
    store.store.load(("\n".join(lines) + "\n").encode(), format=ox.RdfFormat.N_QUADS)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--monolithic-max", type=int, default=2000)
    args = parser.parse_args()
    print(f"{'garments':>9} {'load s':>7} {'project s':>10} {'monolithic s':>13} {'ratio':>7} {'identical':>10} {'peak RSS':>9}")
    for n in args.sizes:
        with PeakRSS() as rss:
            t = time.perf_counter()
            store = synthetic_store(n)
            load = time.perf_counter() - t
            t = time.perf_counter()
            fast = classify(store, "hermit")
            project = time.perf_counter() - t
            mono, same = "-", "-"
            if n <= args.monolithic_max:
                graph = set(store.graph_triples(Graphs.INFERRED))
                t = time.perf_counter()
                whole = classify(store, "hermit", modules="whole")
                mono = time.perf_counter() - t
                same = "yes" if (whole.garments == fast.garments and whole.patterns == fast.patterns
                                 and set(store.graph_triples(Graphs.INFERRED)) == graph) else "no"
        ratio = f"{mono / project:.1f}x" if mono != "-" else "-"
        mono_s = f"{mono:.1f}" if mono != "-" else "-"
        print(f"{n:>9} {load:>7.1f} {project:>10.1f} {mono_s:>13} {ratio:>7} {same:>10} {rss.peak / 2**30:>7.2f} GiB",
              flush=True)


if __name__ == "__main__":
    main()
