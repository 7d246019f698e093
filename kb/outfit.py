"""Outfit files: a body, garments by local name, their dressing order, overrides and anchors.

An outfit file is JSON with only ``{"seamantic": {"outfit": {...}}}`` (see
``kb/ontology/seamantic.schema.json``). Its garments are instantiated under the outfit's name, so
two outfits can order the same garments differently.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from kb.errors import InputError
from kb.garmentcode import check_block, parse_anchor, parse_garment, read_json, units_in_meter
from kb.library import library_garments
from kb.pattern import Garment, GarmentFile

PatternRef = tuple[str, str]
"""A pattern of an outfit: (garment local name, panel name)."""


@dataclass(frozen=True)
class OrderOverride:
    """An explicit statement: pattern ``after`` is dressed after pattern ``before``."""

    after: PatternRef
    before: PatternRef


@dataclass(frozen=True)
class OrderSwitch:
    """From simulation step ``at_step`` on, the garment order is ``dressed_after``."""

    at_step: int
    dressed_after: list[tuple[str, str]]


@dataclass
class Outfit:
    """A resolved outfit. ``garments`` maps each local name to its garment file, re-sourced under
    the outfit's name, with one garment named by the local name and the outfit's anchors applied.
    ``dressed_after`` holds garment pairs ``(A, B)``: A is dressed after B.
    """

    path: str
    name: str
    body: str | None
    garments: dict[str, GarmentFile]
    dressed_after: list[tuple[str, str]]
    overrides: list[OrderOverride]
    switch: OrderSwitch | None = None


def load_outfit_file(path: str | Path) -> Outfit:
    """Read and check one outfit file and the garment files it names."""
    return parse_outfit(read_json(path), path)


def parse_outfit(data: dict, path: str | Path) -> Outfit:
    """An ``Outfit`` from the parsed JSON of an outfit file (see ``load_outfit_file``)."""
    extra = sorted(set(data) - {"seamantic"})
    if extra:
        raise InputError(f"{path}: an outfit file holds only a seamantic block, not {extra[0]!r}")
    spec = check_block(data.get("seamantic"), str(path)).get("outfit")
    if spec is None:
        raise InputError(f"{path}: no seamantic.outfit block")
    name = spec.get("name", Path(path).stem)
    loaded = {local: _garment(local, ref, name, path) for local, ref in spec["garments"].items()}
    garments = {local: gf for local, (gf, _) in loaded.items()}
    for ref, anchor in spec.get("anchors", {}).items():
        local, panel = _pattern(ref, garments, path, "anchors")
        gf = garments[local]
        gf.panels[panel] = dataclasses.replace(
            gf.panels[panel],
            anchor=parse_anchor(anchor, loaded[local][1], f"{path}: anchors[{ref!r}]"))
    overrides = [o for k, entry in enumerate(spec.get("overrides", []))
                 for o in _overrides(entry, garments, path, f"overrides[{k}]")]
    switch = spec.get("switch")
    if switch is not None:
        switch = OrderSwitch(switch["at_step"],
                             _pairs(switch["dressed_after"], garments, path, "switch.dressed_after"))
    return Outfit(str(path), name, spec.get("body"), garments,
                  _pairs(spec.get("dressed_after", []), garments, path, "dressed_after"),
                  overrides, switch)


def _garment(local: str, ref: str, outfit: str, path: str | Path) -> tuple[GarmentFile, float]:
    """The garment file re-sourced under the outfit, and its units (outfit anchors use them)."""
    library = library_garments()
    file = library.get(ref) or Path(path).parent / ref
    if not file.is_file():
        raise InputError(f"{path}: garment {local!r}: unknown garment {ref!r} (no such file, and "
                         f"the library has {', '.join(library) or 'none'})")
    try:
        data = read_json(file)
        gf = parse_garment(data, file)
    except InputError as exc:
        raise InputError(f"{path}: garment {local!r}: {exc}") from None
    if len(gf.garments) != 1:
        raise InputError(f"{path}: garment {local!r}: {file} holds {len(gf.garments)} garments, "
                         f"an outfit garment must be one")
    garment = gf.garments[0]
    return (GarmentFile(gf.path, outfit, dict(gf.panels), gf.stitches,
                        [Garment(local, garment.panels, garment.type)]), units_in_meter(data, file))


def _pattern(ref: str, garments: dict[str, GarmentFile], path, entry: str) -> PatternRef:
    local, _, panel = ref.partition("/")
    if local not in garments:
        raise InputError(f"{path}: {entry}: {ref!r} names garment {local!r}, which is not in the outfit")
    if panel not in garments[local].panels:
        raise InputError(f"{path}: {entry}: {ref!r}: garment {local!r} has no pattern {panel!r}")
    return local, panel


def _patterns(ref: str, garments: dict[str, GarmentFile], path, entry: str) -> list[PatternRef]:
    """A ``garment/panel`` reference, or every pattern of a whole ``garment``."""
    if "/" in ref:
        return [_pattern(ref, garments, path, entry)]
    if ref not in garments:
        raise InputError(f"{path}: {entry}: garment {ref!r} is not in the outfit")
    return [(ref, panel) for panel in garments[ref].panels]


def _overrides(entry: dict, garments, path, at: str) -> list[OrderOverride]:
    pattern = _pattern(entry["pattern"], garments, path, at)
    if "dressed_after" in entry:
        return [OrderOverride(pattern, other) for other in
                _patterns(entry["dressed_after"], garments, path, at) if other != pattern]
    return [OrderOverride(other, pattern) for other in
            _patterns(entry["dressed_before"], garments, path, at) if other != pattern]


def _pairs(pairs: list, garments: dict[str, GarmentFile], path, entry: str) -> list[tuple[str, str]]:
    for k, (a, b) in enumerate(pairs):
        for local in (a, b):
            if local not in garments:
                raise InputError(f"{path}: {entry}[{k}]: garment {local!r} is not in the outfit")
        if a == b:
            raise InputError(f"{path}: {entry}[{k}]: garment {a!r} is dressed after itself")
    return [(a, b) for a, b in pairs]
