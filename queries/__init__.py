"""How it is asked: the SPARQL library (.rq files) and the runner over a store or an endpoint."""

from kb.lazy import lazy_api

__all__, __getattr__ = lazy_api(__name__, {
    "library": "queries.library", "load_query": "queries.library", "Query": "queries.library",
    "run_query": "queries.runner", "format_result": "queries.runner", "Result": "queries.runner",
    "Endpoint": "queries.endpoint", "run_remote": "queries.endpoint", "push": "queries.endpoint",
})
