"""Running library queries over the embedded store, with params bound as RDF terms, and writing
the answers as a table, as SPARQL 1.1 Query Results JSON or as SPARQL 1.1 CSV."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import pyoxigraph as ox
from pyparsing import ParseException
from rdflib.plugins.sparql.parser import parseUpdate

from kb.errors import InputError
from kb.namespaces import PREFIXES, XSD
from kb.outline import ensure_outlines
from kb.store import GarmentStore
from queries.binding import with_values
from queries.library import Query, load_query

Term = ox.NamedNode | ox.BlankNode | ox.Literal

FORMATS = ("table", "json", "csv")


@dataclass
class Result:
    """A query's answer: SELECT variables and rows of terms (``None`` = unbound), or an ASK boolean."""

    variables: list[str]
    rows: list[tuple[Term | None, ...]] = field(default_factory=list)
    boolean: bool | None = None


def is_update(query: Query) -> bool:
    """Whether the text is a SPARQL update, found by parsing: as a query (oxigraph, over an empty
    store, never iterated), then as an update (rdflib's parser, which runs nothing)."""
    try:
        ox.Store().query(query.text, prefixes=PREFIXES)
        return False
    except SyntaxError as as_query:
        try:
            parseUpdate(query.text)
        except ParseException:
            raise InputError(f"{query.path}: not a SPARQL query ({as_query})") from None
        return True


def prepare(name_or_path: str | Path, params: dict[str, str] | None,
            allow_update: bool) -> tuple[Query, dict[str, ox.NamedNode | ox.Literal], bool]:
    """Load a query, bind its params as checked terms (a paged query's text gets its page clause)
    and tell whether it is an (allowed) update."""
    query = load_query(name_or_path)
    terms = query.bind(params or {})
    query = replace(query, text=query.paged_text(params or {}))
    update = is_update(query)
    if update and not allow_update:
        raise InputError(f"query {query.name!r} is a SPARQL update; refused without --allow-update")
    if update and terms:
        raise InputError(f"query {query.name!r}: params cannot be bound in an update")
    return query, terms, update


def run_query(store: GarmentStore, name_or_path: str | Path, params: dict[str, str] | None = None,
              allow_update: bool = False) -> Result:
    """Run a library query (by name) or a ``.rq`` file over the store's union of graphs.

    Params are checked against the query's header and bound by a ``VALUES`` block of their
    N-Triples forms first in the WHERE group: the one mechanism for the embedded store and an
    endpoint (``benchmarks/query_scale.py`` times it beside pyoxigraph's substitutions).
    Updates are refused unless ``allow_update``; an update run returns an empty result. A query
    with an ``outline`` param first loads that garment's outline if the store lacks it.
    """

    query, terms, update = prepare(name_or_path, params, allow_update)
    if query.outline:
        ensure_outlines(store, [terms[query.outline]])
    try:
        if update:
            store.update(query.text)
            return Result([])
        return to_result(store.query(with_values(query.text, terms)))
    except (SyntaxError, RuntimeError, ValueError, OSError) as exc:
        raise InputError(f"query {query.name!r}: {exc}") from None


def to_result(answer) -> Result:
    """A pyoxigraph answer (solutions or boolean) as a Result; CONSTRUCT/DESCRIBE are refused."""
    if isinstance(answer, ox.QueryBoolean):
        return Result([], boolean=bool(answer))
    if not isinstance(answer, ox.QuerySolutions):
        raise InputError("only SELECT and ASK queries can be run (not CONSTRUCT/DESCRIBE)")
    variables = [v.value for v in answer.variables]
    return Result(variables, [tuple(s[v] for v in variables) for s in answer])


def format_result(result: Result, fmt: str = "table") -> str:
    """The result as ``table`` (aligned, CURIEs), ``json`` (SPARQL 1.1 JSON) or ``csv`` (SPARQL 1.1 CSV)."""
    if fmt == "json":
        return json.dumps(to_json(result), ensure_ascii=False, indent=2) + "\n"
    if fmt == "csv":
        return to_csv(result)
    if fmt == "table":
        return to_table(result)
    raise InputError(f"unknown format {fmt!r} (one of {', '.join(FORMATS)})")


def to_json(result: Result) -> dict:
    """The SPARQL 1.1 Query Results JSON document."""
    if result.boolean is not None:
        return {"head": {}, "boolean": result.boolean}
    bindings = [{v: _json_term(t) for v, t in zip(result.variables, row) if t is not None}
                for row in result.rows]
    return {"head": {"vars": result.variables}, "results": {"bindings": bindings}}


def _json_term(term: Term) -> dict:
    if isinstance(term, ox.NamedNode):
        return {"type": "uri", "value": term.value}
    if isinstance(term, ox.BlankNode):
        return {"type": "bnode", "value": term.value}
    if isinstance(term, ox.Literal):
        out = {"type": "literal", "value": term.value}
        if term.language:
            out["xml:lang"] = term.language
        elif term.datatype.value != XSD + "string":
            out["datatype"] = term.datatype.value
        return out
    raise InputError(f"cannot write {term} as SPARQL JSON")


def to_csv(result: Result) -> str:
    """SPARQL 1.1 CSV: a header of variable names, then IRIs, lexical forms and ``_:`` blank nodes."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\r\n")
    if result.boolean is not None:
        writer.writerow(["boolean"])
        writer.writerow(["true" if result.boolean else "false"])
        return out.getvalue()
    writer.writerow(result.variables)
    for row in result.rows:
        writer.writerow(["" if t is None else f"_:{t.value}" if isinstance(t, ox.BlankNode) else t.value
                         for t in row])
    return out.getvalue()


def compact(term: Term | None) -> str:
    """A term for people: a CURIE where a project prefix fits, a plain value for strings and numbers."""
    if term is None:
        return ""
    if isinstance(term, ox.NamedNode):
        for prefix, ns in PREFIXES.items():
            if term.value.startswith(ns):
                return f"{prefix}:{term.value[len(ns):]}"
        return str(term)
    if isinstance(term, ox.Literal) and not term.language:
        return term.value
    return str(term)


def to_table(result: Result) -> str:
    """Aligned columns with a header line, and the row count."""
    if result.boolean is not None:
        return ("yes" if result.boolean else "no") + "\n"
    cells = [result.variables] + [[compact(t) for t in row] for row in result.rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(result.variables))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    lines.append(f"({len(result.rows)} row{'s' if len(result.rows) != 1 else ''})")
    return "\n".join(lines) + "\n"
