"""Remote stores: the SPARQL 1.1 protocol for queries and updates, and the SPARQL 1.1 Graph Store
HTTP protocol for pushing named graphs. Standard library HTTP only (urllib).

The protocol has no parameter bindings, so params are bound by a ``VALUES`` block of
N-Triples-serialised, already validated terms; raw input never reaches the query text. The block
opens the WHERE group rather than trailing the query: a trailing VALUES is joined after GROUP BY
and HAVING and outside every FILTER (SPARQL 1.1, 18.2.4.3), so it could not bind ``?n`` in
``HAVING (COUNT(?p) >= ?n)``; first in the group it binds like pyoxigraph's substitutions do.
"""

from __future__ import annotations

import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pyoxigraph as ox

from kb.errors import InputError
from kb.namespaces import PREFIXES
from kb.store import GarmentStore
from queries.binding import with_values
from queries.runner import Result, prepare, to_result

TIMEOUT_S = 60.0
"""Seconds to wait for one HTTP exchange."""


@dataclass(frozen=True)
class Endpoint:
    """A remote store's three URLs: SPARQL query, SPARQL update and Graph Store protocol."""

    query_url: str
    update_url: str
    gsp_url: str

    @classmethod
    def at(cls, url: str, gsp: str | None = None) -> Endpoint:
        """From an ``oxigraph serve`` base URL (``URL/query``, ``URL/update``, ``URL/store``), or from
        an explicit query URL ending in ``/query`` or ``/sparql`` (then ``gsp`` names the GSP URL)."""
        parsed = urllib.parse.urlparse(url)
        if parsed.scheme not in ("http", "https") or not parsed.netloc:
            raise InputError(f"{url}: not an http(s) endpoint URL")
        base = url.rstrip("/")
        for tail in ("/query", "/sparql"):
            if base.endswith(tail):
                root = base[: -len(tail)]
                return cls(base, root + "/update", gsp or root + "/store")
        return cls(base + "/query", base + "/update", gsp or base + "/store")

    def _send(self, url: str, data: bytes | None, content_type: str | None, accept: str | None = None,
              method: str = "POST") -> bytes:
        headers = {k: v for k, v in (("Content-Type", content_type), ("Accept", accept)) if v}
        request = urllib.request.Request(url, data=data, headers=headers, method=method)
        try:
            with urllib.request.urlopen(request, timeout=TIMEOUT_S) as response:
                return response.read()
        except urllib.error.HTTPError as exc:
            detail = exc.read().decode("utf-8", "replace").strip().splitlines()
            raise InputError(f"{url}: HTTP {exc.code} {exc.reason}"
                             + (f": {detail[0]}" if detail else "")) from None
        except (urllib.error.URLError, OSError) as exc:
            raise InputError(f"{url}: cannot reach the endpoint ({exc})") from None

    def select(self, text: str, bindings: dict[str, ox.NamedNode | ox.Literal] | None = None) -> Result:
        """Run a SELECT/ASK query (project prefixes added, params as a trailing VALUES block)."""
        body = prologue() + with_values(text, bindings or {})
        answer = self._send(self.query_url, body.encode("utf-8"), "application/sparql-query",
                            "application/sparql-results+json")
        try:
            return to_result(ox.parse_query_results(answer, format=ox.QueryResultsFormat.JSON))
        except (SyntaxError, ValueError) as exc:
            raise InputError(f"{self.query_url}: bad SPARQL JSON results ({exc})") from None

    def update(self, text: str) -> None:
        self._send(self.update_url, (prologue() + text).encode("utf-8"), "application/sparql-update")

    def put_graph(self, graph: ox.NamedNode, ntriples: bytes) -> None:
        """Replace one named graph (Graph Store protocol PUT ``?graph=<iri>``)."""
        url = self.gsp_url + "?" + urllib.parse.urlencode({"graph": graph.value})
        self._send(url, ntriples, "application/n-triples", method="PUT")


def prologue() -> str:
    """PREFIX declarations for the project prefixes (the embedded store gets them as an argument)."""
    return "".join(f"PREFIX {p}: <{ns}>\n" for p, ns in PREFIXES.items())


def run_remote(endpoint: Endpoint, name_or_path: str | Path, params: dict[str, str] | None = None,
               allow_update: bool = False) -> Result:
    """The remote twin of ``queries.runner.run_query``: the same checks, the same Result."""
    query, terms, update = prepare(name_or_path, params, allow_update)
    if update:
        endpoint.update(query.text)
        return Result([])
    return endpoint.select(query.text, terms)


def push(store: GarmentStore, endpoint: Endpoint) -> dict[str, int]:
    """Upload every named graph of the store (replacing it remotely); returns triples per graph IRI."""
    sent = {}
    for graph in sorted(store.store.named_graphs(), key=lambda n: n.value):
        if not isinstance(graph, ox.NamedNode):
            continue
        triples = store.graph_triples(graph)
        endpoint.put_graph(graph, ox.serialize(triples, format=ox.RdfFormat.N_TRIPLES))
        sent[graph.value] = len(triples)
    return sent
