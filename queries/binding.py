"""Binding query parameters as RDF terms: a VALUES block of checked terms in N-Triples form, put
first in the query's WHERE group. The embedded and the remote runner both bind this way, so no raw
input ever reaches the query text."""

from __future__ import annotations

import re

import pyoxigraph as ox

from kb.errors import InputError

# What can hold a brace that does not open a group: comments, strings, IRIs; and parentheses,
# inside which a SELECT expression's EXISTS { } sits.
_TOKENS = re.compile("|".join([
    r"#[^\n]*",                                  # comment
    r'"""[\s\S]*?"""', r"'''[\s\S]*?'''",        # long strings
    r'"(?:[^"\\\n]|\\.)*"', r"'(?:[^'\\\n]|\\.)*'",  # strings
    r'<[^<>"{}|^`\\\x00-\x20]*>',                 # IRI
    r"[(){]",
]))


def with_values(text: str, bindings: dict[str, ox.NamedNode | ox.Literal]) -> str:
    """The query with ``VALUES (?a ?b) { (<iri> "lit") }`` first in its WHERE group, built from
    checked terms in their N-Triples form."""
    if not bindings:
        return text
    names = " ".join(f"?{ox.Variable(name).value}" for name in bindings)
    terms = " ".join(str(term) for term in bindings.values())
    depth = 0
    for token in _TOKENS.finditer(text):
        depth += {"(": 1, ")": -1}.get(token.group(), 0)
        if token.group() == "{" and depth == 0:
            at = token.end()
            return f"{text[:at]}\n  VALUES ({names}) {{ ({terms}) }}\n{text[at:]}"
    raise InputError("the query has no WHERE group to bind params in")
