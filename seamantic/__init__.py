"""seamantic: a knowledge base for virtual garments. The front door: the CLI and the pipeline."""
