"""How it is asked: the SPARQL library (.rq files) and the runner over a store or an endpoint."""
