"""The classification report in words: why a garment is in its class, what clashes, and the
table / Markdown / JSON renderings.

Explanations evaluate the TBox definitions (:class:`reasoning.owl.Condition`) on a garment's closed
facts; the reasoner decides, this module only words its answer.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

from reasoning.closure import GarmentFacts, PatternFacts
from reasoning.owl import Condition

Definitions = dict[str, tuple[list[Condition], list[Condition]]]


@dataclass
class ClassificationReport:
    """What one classification run found. ``seconds``: wall time of the whole run.

    ``garments``: ``{iri, name, classes, because}``, classes most specific first (local names);
    ``patterns``: ``{iri, name, garment, classes}``.
    """

    reasoner: str
    seconds: float
    garments: list[dict] = field(default_factory=list)
    patterns: list[dict] = field(default_factory=list)

    def to_json(self) -> dict:
        out = asdict(self)
        del out["patterns"]
        return out


def render(report: ClassificationReport, fmt: str = "table") -> str:
    """The report as an aligned text table, a Markdown table or JSON."""
    if fmt == "json":
        return json.dumps(report.to_json(), indent=2)
    rows = [(g["name"], ", ".join(g["classes"]), g["because"]) for g in report.garments]
    head = ("garment", "classes", "because")
    footer = f"{len(rows)} garments classified by {report.reasoner} in {report.seconds:.2f} s"
    if fmt == "markdown":
        lines = ["| " + " | ".join(head) + " |", "|---|---|---|"]
        lines += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
        return "\n".join(lines + ["", footer])
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(2)]
    lines = [f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]}".rstrip() for r in [head, *rows]]
    return "\n".join(lines + [footer])


def local(iri: str) -> str:
    return iri.rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def because(garment: GarmentFacts, cls: str, defs: Definitions, pattern_classes: dict[str, set]) -> str:
    """Why ``garment`` is a ``cls``, in words: which patterns lie on which hulls, which lie nowhere."""
    facts: list[str] = []
    absent: list[str] = []
    for cond in _conjuncts(cls, defs):
        _explain(cond, garment, defs, pattern_classes, facts, absent)
    if not facts and not absent:
        facts = [f"'{p.name}' lies on {'/'.join(sorted(map(local, p.hulls))) or 'no hull'}" for p in garment.patterns]
    words = [("pattern " + f) if i == 0 else f for i, f in enumerate(dict.fromkeys(facts))]
    hulls = [h for kind, h in dict.fromkeys(absent) if kind == "on"]
    classes = [c for kind, c in dict.fromkeys(absent) if kind == "is"]
    if hulls:
        words.append("no pattern lies on " + _join(hulls))
    if classes:
        words.append("no pattern is a " + _join(classes))
    return "; ".join(words) or "it has no patterns"


def clash(garment: GarmentFacts, defs: Definitions) -> str:
    """Why ``garment``'s asserted classes (or those of its patterns) cannot hold, in words."""
    for cls in sorted(local(t) for t in garment.types):
        for cond in _conjuncts(cls, defs):
            if not _holds(cond, garment, None, defs):
                return f"garment '{garment.name}' is asserted {cls}, but {_failure(cond, garment, cls, defs)}"
    for p in garment.patterns:
        for cls in sorted(local(t) for t in p.types):
            for cond in _conjuncts(cls, defs):
                if not _holds(cond, garment, p, defs):
                    lies = "/".join(sorted(map(local, p.hulls))) or "no hull"
                    return (f"pattern '{p.name}' of garment '{garment.name}' is asserted {cls}, but it lies on "
                            f"{lies}; {cls} requires {_phrase(cond)}")
    asserted = ", ".join(sorted(local(t) for t in garment.types))
    return f"garment '{garment.name}' cannot be {asserted} at once (these classes are disjoint)"


def _conjuncts(cls: str, defs: Definitions) -> list[Condition]:
    equivalent, supers = defs.get(cls, ([], []))
    out: list[Condition] = []
    for cond in [*equivalent[:1], *supers]:
        out.extend(cond.args if cond.op == "and" else [cond])
    return out


def _holds(cond: Condition, garment: GarmentFacts, pattern: PatternFacts | None, defs: Definitions) -> bool:
    """``cond`` evaluated on the closed facts (the garment, or one of its patterns)."""
    op = cond.op
    if op == "and":
        return all(_holds(c, garment, pattern, defs) for c in cond.args)
    if op == "or":
        return any(_holds(c, garment, pattern, defs) for c in cond.args)
    if op == "not":
        return not _holds(cond.args[0], garment, pattern, defs)
    if op == "part":
        return any(_holds(cond.args[0], garment, p, defs) for p in garment.patterns)
    if op == "on":
        return pattern is not None and bool({local(h) for h in pattern.hulls} & cond.hulls)
    if op == "class":
        asserted = {local(t) for t in (pattern.types if pattern else garment.types)}
        base = "ClothPattern" if pattern else "Garment"
        if cond.name in asserted or cond.name == base:
            return True
        equivalent, _ = defs.get(cond.name, ([], []))
        return any(_holds(c, garment, pattern, defs) for c in equivalent)
    return True


def _explain(cond, garment, defs, pattern_classes, facts, absent) -> None:
    if cond.op == "class" and cond.name not in ("Garment", "ClothPattern"):
        for c in _conjuncts(cond.name, defs):
            _explain(c, garment, defs, pattern_classes, facts, absent)
    elif cond.op == "and":
        for c in cond.args:
            _explain(c, garment, defs, pattern_classes, facts, absent)
    elif cond.op == "or":
        branch = next((c for c in cond.args if _holds(c, garment, None, defs)), None)
        if branch is not None:
            _explain(branch, garment, defs, pattern_classes, facts, absent)
    elif cond.op == "part":
        inner = cond.args[0]
        for p in garment.patterns:
            if inner.op == "on" and {local(h) for h in p.hulls} & inner.hulls:
                facts.append(f"'{p.name}' lies on {'/'.join(sorted({local(h) for h in p.hulls} & inner.hulls))}")
                return
            if inner.op == "class" and inner.name in pattern_classes.get(p.iri, ()):
                facts.append(f"'{p.name}' is a {inner.name}")
                return
    elif cond.op == "not" and cond.args[0].op == "part":
        inner = cond.args[0].args[0]
        if inner.op == "on":
            absent.extend(("on", h) for h in sorted(inner.hulls))
        elif inner.op == "class":
            absent.append(("is", inner.name))


def _failure(cond: Condition, garment: GarmentFacts, cls: str, defs: Definitions) -> str:
    if cond.op == "not" and cond.args[0].op == "part":
        inner = cond.args[0].args[0]
        hits = [p for p in garment.patterns if _holds(inner, garment, p, defs)]
        if inner.op == "on":
            hulls = sorted({local(h) for p in hits for h in p.hulls} & inner.hulls)
            lying = ", ".join(f"pattern '{p.name}' lies on {'/'.join(sorted({local(h) for h in p.hulls} & inner.hulls))}"
                              for p in hits)
            return f"{lying}; {cls} admits no pattern on {'/'.join(hulls)}"
        return f"pattern '{hits[0].name}' is a {_phrase(inner)}; {cls} admits none"
    if cond.op == "class" and cond.name not in ("Garment", "ClothPattern"):
        for c in _conjuncts(cond.name, defs):
            if not _holds(c, garment, None, defs):
                return _failure(c, garment, cls, defs)
    return f"{cls} requires {_phrase(cond)}"


def _phrase(cond: Condition) -> str:
    """A condition in words, e.g. "a pattern on torso and a pattern on bothLegs"."""
    if cond.op == "and":
        return " and ".join(_phrase(c) for c in cond.args)
    if cond.op == "or":
        return " or ".join(f"({_phrase(c)})" if c.op == "and" else _phrase(c) for c in cond.args)
    if cond.op == "not":
        return f"not {_phrase(cond.args[0])}"
    if cond.op == "part":
        inner = cond.args[0]
        return f"a pattern on {'/'.join(sorted(inner.hulls))}" if inner.op == "on" else f"a {_phrase(inner)} part"
    if cond.op == "on":
        return "/".join(sorted(cond.hulls))
    return cond.name or "a condition the report cannot word"


def _join(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]
