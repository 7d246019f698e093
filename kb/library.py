"""The bundled library: garment files in ``kb/library/garments``, outfits in ``kb/library/outfits``."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from kb.errors import InputError

LIBRARY_DIR = Path(str(resources.files("kb") / "library"))


def _named_files(folder: str) -> dict[str, Path]:
    return {p.stem: p for p in sorted((LIBRARY_DIR / folder).glob("*.json"))}


def library_garments() -> dict[str, Path]:
    """Bundled garment files by name (``shirt``, ``skirt``, ...)."""
    return _named_files("garments")


def library_outfits() -> dict[str, Path]:
    """Bundled outfit files by name (``fig6``, ``sleeves``, ...)."""
    return _named_files("outfits")


def resolve_outfit(name_or_path: str | Path) -> Path:
    """A bundled outfit's file by name, or an outfit file path; anything else is an InputError."""
    outfits = library_outfits()
    if str(name_or_path) in outfits:
        return outfits[str(name_or_path)]
    path = Path(name_or_path)
    if path.is_file():
        return path
    raise InputError(f"{name_or_path}: no such outfit file or library outfit "
                     f"(known: {', '.join(outfits) or 'none'})")
