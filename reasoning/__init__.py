"""What follows: HermiT/Pellet through owlready2, closure, defaults with overrides, layers, SHACL."""

from kb.lazy import lazy_api

__all__, __getattr__ = lazy_api(__name__, {
    "classify": "reasoning.classify", "InconsistentError": "reasoning.classify",
    "ClassificationReport": "reasoning.report", "render": "reasoning.report",
    "compute_order": "reasoning.order", "CycleError": "reasoning.order",
    "layers": "reasoning.layers", "summarise": "reasoning.summary",
    "validate": "reasoning.validate", "ValidationReport": "reasoning.validate",
})
