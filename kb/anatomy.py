"""The paper's abstract body: its 11 feature points, 8 segment hulls and Table 1.

These are the local names of individuals of ``g:BodyFeaturePoint`` and ``g:BodySegmentHull`` in
``kb/ontology/garment.ttl``; a test checks that both say the same.
"""

FEATURE_POINTS = (
    "neckBack", "neckFront", "rightNeck", "leftNeck", "leftUpperArm", "rightUpperArm",
    "leftNipple", "rightNipple", "waistGirthPoint", "waistToHipPointRight", "waistToHipPointLeft",
)
"""The body feature points (bfp)."""

HULLS = ("neck", "leftArm", "rightArm", "torso", "leftLeg", "rightLeg", "bothLegs", "torsoAndLegs")
"""The body segment hulls (bsh)."""

_TORSO_POINTS = ("neckBack", "neckFront", "leftNipple", "rightNipple", "waistGirthPoint",
                 "waistToHipPointRight", "waistToHipPointLeft")

FEATURE_POINTS_ON_SEGMENT: dict[str, tuple[str, ...]] = {
    "neck": ("neckBack", "neckFront", "rightNeck", "leftNeck"),
    "leftArm": ("leftUpperArm",),
    "rightArm": ("rightUpperArm",),
    "torso": _TORSO_POINTS,
    "leftLeg": ("waistToHipPointLeft",),
    "rightLeg": ("waistToHipPointRight",),
    "bothLegs": ("waistToHipPointLeft", "waistToHipPointRight", "waistGirthPoint"),
    "torsoAndLegs": _TORSO_POINTS,
}
"""Table 1, ``featurePointsOnSegment``: hull -> the feature points on it (25 pairs)."""
