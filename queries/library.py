"""The SPARQL query library: the ``.rq`` files of this package and their header comments.

Each file starts with a comment block::

    # name: garments-of-class
    # answers: the garments of a class, asserted or inferred
    # param class: IRI — the garment class, e.g. g:Dress

A param's type (``IRI``, ``xsd:string`` or ``xsd:integer``) decides how a ``key=value`` string
becomes an RDF term; the value is checked and bound as a term, never pasted into the query text.

A query over a whole collection is paged: ``# page: 100`` in its header gives it the params
``limit`` (default 100) and ``offset`` (default 0), and its text ends with ``LIMIT ?limit OFFSET ?offset``,
which ``paged_text`` fills with the checked, non-negative integers. Pages follow the store's order,
which is stable while the store is unchanged (sorting a whole collection would cost more than the
query; the small answers of the other queries are sorted).

A query that reads a garment's edges and seams says which IRI param names the garment: ``# outline:
garment``. The embedded runner then loads that outline from the garment's file if the collection was
imported without outlines (``kb.outline``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from pyoxigraph import Literal, NamedNode

from kb.errors import InputError
from kb.namespaces import PREFIXES, XSD

LIBRARY_DIR = Path(__file__).resolve().parent
"""Where the bundled ``.rq`` files live."""

PARAM_TYPES = ("IRI", "xsd:string", "xsd:integer")

_HEADER = re.compile(r"#\s*(name|answers|param|page|outline)\s*([A-Za-z_][A-Za-z0-9_]*)?\s*:\s*(.*)$")
_PARAM = re.compile(r"(\S+)\s*(?:—|--|-)\s*(.*)$")
_IRI_FORBIDDEN = re.compile(r'[\x00-\x20<>"{}|^`\\]')
_CURIE = re.compile(r"([A-Za-z][A-Za-z0-9_-]*):(.*)$", re.S)
_INTEGER = re.compile(r"[+-]?[0-9]+")
_PAGE_CLAUSE = "LIMIT ?limit OFFSET ?offset"
PAGE_PARAMS = ("limit", "offset")


@dataclass(frozen=True)
class Param:
    """A declared query parameter: a variable bound to one RDF term of ``type``."""

    name: str
    type: str
    meaning: str
    default: str | None = None

    def term(self, value: str, query: str) -> NamedNode | Literal:
        """The RDF term for a ``--param`` string; bad values raise InputError naming query and param."""
        where = f"query {query!r}, param {self.name!r}"
        if self.type == "IRI":
            return NamedNode(_iri(value, where))
        if self.type == "xsd:integer":
            if not _INTEGER.fullmatch(value):
                raise InputError(f"{where}: {value!r} is not an xsd:integer")
            return Literal(str(int(value)), datatype=NamedNode(XSD + "integer"))
        if "\x00" in value:
            raise InputError(f"{where}: a NUL character is not allowed in a string")
        return Literal(value)


def _iri(value: str, where: str) -> str:
    """A full IRI, or a ``g:``/``id:`` (or other project prefix) CURIE expanded to one."""
    if _IRI_FORBIDDEN.search(value) or not value:
        raise InputError(f"{where}: {value!r} is not a valid IRI (no spaces, quotes, <>{{}}|^`\\)")
    match = _CURIE.match(value)
    if match and match.group(1) in PREFIXES:
        value = PREFIXES[match.group(1)] + match.group(2)
    elif not (match and (match.group(2).startswith("//") or match.group(1) == "urn")):
        raise InputError(f"{where}: {value!r} is neither an absolute IRI nor a CURIE with a known "
                         f"prefix ({', '.join(sorted(PREFIXES))})")
    try:
        return NamedNode(value).value
    except ValueError as exc:
        raise InputError(f"{where}: {value!r} is not a valid IRI ({exc})") from None


@dataclass(frozen=True)
class Query:
    """One query: its name, what it answers, its declared params and its SPARQL text."""

    name: str
    answers: str
    params: tuple[Param, ...]
    text: str
    path: Path
    page: int | None = None
    """Default rows per page of a paged query; None for a query that is not paged."""
    outline: str | None = None
    """The IRI param naming the garment whose outline (edges, seams) the query reads, if any."""

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        known = ", ".join(p.name for p in self.params) or "none"
        raise InputError(f"query {self.name!r}: unknown param {name!r} (its params: {known})")

    def bind(self, values: dict[str, str]) -> dict[str, NamedNode | Literal]:
        """Checked RDF terms for all declared params but the page ones; unknown or missing params
        raise InputError."""
        terms = {name: self.param(name).term(value, self.name) for name, value in values.items()}
        missing = [p.name for p in self.params if p.name not in values and p.default is None]
        if missing:
            raise InputError(f"query {self.name!r}: missing param {', '.join(missing)} "
                             f"(give --param {missing[0]}=VALUE)")
        return {name: term for name, term in terms.items() if name not in PAGE_PARAMS}

    def paged_text(self, values: dict[str, str]) -> str:
        """The text with its page clause filled from ``limit``/``offset`` (or their defaults)."""
        if self.page is None:
            return self.text
        limit, offset = (int(self.param(n).term(values.get(n, self.param(n).default), self.name).value)
                         for n in PAGE_PARAMS)
        if limit < 0 or offset < 0:
            raise InputError(f"query {self.name!r}: limit and offset must not be negative")
        return self.text.replace(_PAGE_CLAUSE, f"LIMIT {limit} OFFSET {offset}")


def parse_query_file(path: Path) -> Query:
    """Read a ``.rq`` file and its header; a file without a header has its stem as name and no params."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the query ({exc})") from None
    name, answers, params, page, outline = path.stem, "", [], None, None
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        match = _HEADER.match(line)
        if not match:
            continue
        key, pname, rest = match.groups()
        if key == "name":
            name = rest.strip()
        elif key == "answers":
            answers = rest.strip()
        elif key == "outline":
            outline = rest.strip()
        elif key == "page":
            if not rest.strip().isdigit() or _PAGE_CLAUSE not in text:
                raise InputError(f"{path}: bad page line {line!r} (want '# page: ROWS' and the text "
                                 f"ending with '{_PAGE_CLAUSE}')")
            page = int(rest)
            params += [Param("limit", "xsd:integer", "rows per page", str(page)),
                       Param("offset", "xsd:integer", "rows to skip", "0")]
        else:
            typed = _PARAM.match(rest.strip())
            if pname is None or typed is None or typed.group(1) not in PARAM_TYPES:
                raise InputError(f"{path}: bad param line {line!r} (want '# param NAME: "
                                 f"{'|'.join(PARAM_TYPES)} — meaning')")
            params.append(Param(pname, typed.group(1), typed.group(2).strip()))
    if outline is not None and not any(p.name == outline and p.type == "IRI" for p in params):
        raise InputError(f"{path}: '# outline: {outline}' must name one of its IRI params")
    return Query(name, answers, tuple(params), text, path, page, outline)


def library() -> dict[str, Query]:
    """The bundled queries by name, sorted."""
    queries = [parse_query_file(p) for p in sorted(LIBRARY_DIR.glob("*.rq"))]
    return {q.name: q for q in queries}


def load_query(name_or_path: str | Path) -> Query:
    """A library query by name, or a ``.rq`` file by path."""
    path = Path(name_or_path)
    if path.suffix == ".rq" or path.is_file():
        if not path.is_file():
            raise InputError(f"{path}: no such query file")
        return parse_query_file(path)
    queries = library()
    if str(name_or_path) not in queries:
        raise InputError(f"{name_or_path}: no such query in the library (seamantic query --list)")
    return queries[str(name_or_path)]
