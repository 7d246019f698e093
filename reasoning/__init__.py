"""What follows: HermiT/Pellet through owlready2, closure, defaults with overrides, layers, SHACL."""
