"""What is stated: the ontology, garment files and importers, bodies, the RDF store."""
