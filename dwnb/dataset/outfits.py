"""Outfits of a dataset sample: which garments are worn together, in which layer order.

A sample is built around its spec's class (the class it counts for). With probability
``outfit_share`` it becomes an outfit: an upper garment (tee, sleeveless tee, jacket or
hooded jacket) with a lower one (trousers or a skirt), or a jacket over a dress; a
jumpsuit is always worn alone, and the rest of the time every garment is worn alone
over plain underclothes. Layer order, bottom first (``dwnb.drape.drape``'s order): the
lower garment under the top (worn untucked, over the waistband), the dress under the
jacket. Every garment of an outfit is drawn from the spec's seed and shares its split.
"""
from __future__ import annotations

import numpy as np

from dwnb.pattern.kinds import CLASS_KINDS, FULL, LOWER, UPPER

__all__ = ["outfit_classes", "UPPERS", "LOWERS", "JACKETS", "DRESSES"]

UPPERS = tuple(c for c, k in CLASS_KINDS.items() if k == UPPER)
LOWERS = tuple(c for c, k in CLASS_KINDS.items() if k == LOWER)
JACKETS = ("jacket", "jacket_hood")
DRESSES = ("dress_sleeveless", "wb_dress_sleeveless")


def outfit_classes(garment_class: str, rng: np.random.Generator, outfit_share: float = 0.5) -> tuple[list[str], int]:
    """(classes in layer order, bottom first; the index of ``garment_class`` in it)."""
    if garment_class not in CLASS_KINDS:
        raise ValueError(f"garment_class: expected one of {', '.join(CLASS_KINDS)}, got {garment_class!r}")
    if not 0 <= outfit_share <= 1:
        raise ValueError(f"outfit_share: expected a fraction in [0, 1], got {outfit_share}")
    kind = CLASS_KINDS[garment_class]
    if rng.uniform() >= outfit_share or garment_class == "jumpsuit_sleeveless":
        return [garment_class], 0
    if kind == UPPER:
        # a jacket goes over a dress now and then; everything else over trousers or a skirt
        if garment_class in JACKETS and rng.uniform() < 0.3:
            return [str(rng.choice(DRESSES)), garment_class], 1
        return [str(rng.choice(LOWERS)), garment_class], 1
    if kind == LOWER:
        return [garment_class, str(rng.choice(UPPERS))], 0
    assert kind == FULL
    if rng.uniform() < 0.5:  # a dress alone half the time even in outfit draws: dresses are mostly worn so
        return [garment_class], 0
    return [garment_class, str(rng.choice(JACKETS))], 0
