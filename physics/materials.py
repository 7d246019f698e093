"""Fabric presets for the cloth solver: stretch, bending, density, friction, damping.

Units: ``density`` kg/m²; ``stretch_compliance`` m/N (XPBD compliance of an edge's distance
constraint, the inverse of a membrane stiffness); ``bending_stiffness`` N·m (isometric bending);
``friction`` dimensionless Coulomb coefficient against the body; ``damping`` 1/s (velocity decay rate);
``max_stretch`` the strain limit, the longest a cloth edge may get as a multiple of its rest length.
The mesh's edges carry shear as well as stretch (a diagonal lengthens as the weave shears), so the
limit is loose: it leaves the drape to the compliance and only stops the runaway stretch of a panel
that a seam drags across the body (see ``physics.cloth.solver.fit_lengths``).
"""

from __future__ import annotations

from dataclasses import dataclass

from kb.errors import InputError


@dataclass(frozen=True)
class Material:
    """One fabric. See the module docstring for units."""

    name: str
    density: float
    stretch_compliance: float
    bending_stiffness: float
    friction: float
    damping: float
    max_stretch: float = 1.5


MATERIALS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("cotton", density=0.15, stretch_compliance=1e-4, bending_stiffness=2e-5,
                 friction=0.5, damping=4.0),
        Material("denim", density=0.40, stretch_compliance=2e-5, bending_stiffness=4e-4,
                 friction=0.6, damping=4.0),
        Material("knit", density=0.25, stretch_compliance=1e-3, bending_stiffness=2e-6,
                 friction=0.4, damping=4.0, max_stretch=2.0),
    )
}


def material(name: str) -> Material:
    """The preset called ``name`` (cotton, denim, knit)."""
    try:
        return MATERIALS[name]
    except KeyError:
        raise InputError(f"unknown material {name!r}; presets: {', '.join(MATERIALS)}") from None
