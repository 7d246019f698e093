"""Layer numbers of an outfit's patterns, for the CLI and for semantic collision handling."""

from __future__ import annotations

from kb.errors import InputError
from kb.store import GarmentStore
from reasoning.order import compute_order


def layers(store: GarmentStore, outfit_iri: str) -> list[dict]:
    """``{pattern, garment, iri, layer, source}`` per pattern of the outfit, innermost first.

    ``pattern`` and ``garment`` are names ("shirt/collar", "shirt"). ``source`` says what places the
    pattern: "explicit" when an explicit statement dresses it after another pattern, else "default"
    (from the garment order; for an innermost pattern, the pairs that dress others over it), "none"
    when nothing orders it. Recomputes ``graph/order``.
    """
    outfits = compute_order(store)
    if outfit_iri not in outfits:
        raise InputError(f"outfit <{outfit_iri}> is not in the store")
    o = outfits[outfit_iri]
    over: dict[str, str] = {}
    under: dict[str, str] = {}
    for (a, b), src in o.pairs.items():
        if over.get(a) != "explicit":
            over[a] = src
        if under.get(b) != "explicit":
            under[b] = src
    source = {**under, **over}
    rows = [{"pattern": o.names[p], "garment": o.names[g], "iri": p, "layer": o.layer[p],
             "source": source.get(p, "none")} for p, g in o.garment_of.items()]
    return sorted(rows, key=lambda r: (r["layer"], r["pattern"]))
