"""Garment kinds: where on the body a garment hangs from, the one source for every floor.

``upper`` hangs from the shoulders (tees, jackets), ``lower`` from the waist (skirts,
trousers), ``full`` from the shoulders down past the hips (dresses, jumpsuits). The
12 template classes have fixed kinds; a pattern of unknown class is classified from
its geometry by dwnb.drape.placement.garment_kind (upper or lower: where it is hung)."""
from __future__ import annotations

__all__ = ["CLASS_KINDS", "GARMENT_KINDS", "LOWER", "FULL", "UPPER", "kind_of_class"]

UPPER, LOWER, FULL = "upper", "lower", "full"
GARMENT_KINDS = (UPPER, LOWER, FULL)

CLASS_KINDS = {
    "tee": UPPER, "tee_sleeveless": UPPER, "jacket": UPPER, "jacket_hood": UPPER,
    "pants_straight_sides": LOWER, "wb_pants_straight": LOWER,
    "skirt_2_panels": LOWER, "skirt_4_panels": LOWER, "skirt_8_panels": LOWER,
    "dress_sleeveless": FULL, "wb_dress_sleeveless": FULL, "jumpsuit_sleeveless": FULL,
}


def kind_of_class(garment_class: str) -> str:
    """The kind of one of the 12 template classes (ValueError for another name)."""
    try:
        return CLASS_KINDS[garment_class]
    except KeyError:
        raise ValueError(f"garment class: expected one of {', '.join(CLASS_KINDS)}, got {garment_class!r}") from None
