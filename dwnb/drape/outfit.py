"""The garments of one drape in layer order (``Outfit``), and the drape's first phase:
placing them on the body and freeing them from it (``place_and_prepass``).

Each garment is placed around the body in its design pose (``placement``), panels
that cross each other are moved apart and the garment is pushed out of the body
(``prepass``). Several garments are then ordered bottom layer first
(``layers.garment_layers``: the garment whose lowest part is lowest comes first), the
order in which they are sewn, each against the body and the layers under it.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dwnb.core.cloth import has_intersections
from dwnb.drape.config import DrapeError
from dwnb.drape.layers import garment_layers
from dwnb.drape.placement import placement_offset
from dwnb.drape.prepass import clear_panels, free_faces, push_out_of_body, separate_panels
from dwnb.mesh.garment import Garment

if TYPE_CHECKING:
    from dwnb.drape.run import DrapeRun

__all__ = ["Outfit", "layer_order", "place_and_prepass"]


@dataclass
class Outfit:
    """The garments of a drape in layer order (bottom first), concatenated.

    garments      the meshed garments
    kinds         'upper' or 'lower' for each (``placement.garment_kind``)
    offsets       each garment's first vertex in the concatenation
    face_offsets  each garment's first face
    faces         (#F, 3) the concatenation's faces
    pairs         (#P, 2) every garment's stitch pairs, in the concatenation's vertex ids
    rest          (#F, 3, 2) the rest shape (the waists' shrunk in place)
    """

    garments: list[Garment]
    kinds: list[str]
    offsets: list[int]
    face_offsets: list[int]
    faces: np.ndarray
    pairs: np.ndarray
    rest: np.ndarray

    @classmethod
    def of(cls, garments: Iterable[Garment], kinds: Iterable[str], offsets: Sequence[int] | None = None,
           faces: np.ndarray | None = None, rest: np.ndarray | None = None) -> Outfit:
        """The outfit of ``garments`` (in that order); ``offsets``, ``faces`` and ``rest``
        are those of a drape's result where given, else concatenated here."""
        garments = list(garments)
        sizes = [g.num_vertices for g in garments]
        if offsets is None:
            offsets = [int(o) for o in np.cumsum([0] + sizes[:-1])]
        face_offsets = [int(o) for o in np.cumsum([0] + [len(g.faces) for g in garments[:-1]])]
        if faces is None:
            faces = np.concatenate([g.faces + o for g, o in zip(garments, offsets)])
        if rest is None:
            rest = np.concatenate([g.rest_positions for g in garments])
        pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(garments, offsets)])
        return cls(garments, list(kinds), list(offsets), face_offsets, faces, pairs, rest)

    def vertex_slice(self, i: int) -> slice:
        return slice(self.offsets[i], self.offsets[i] + self.garments[i].num_vertices)

    def face_slice(self, i: int) -> slice:
        return slice(self.face_offsets[i], self.face_offsets[i] + len(self.garments[i].faces))


def place_and_prepass(run: DrapeRun, garments: list[Garment]) -> None:
    """Places each garment on the run's body (in the design pose), frees it from the
    body, and sets ``run.outfit`` (bottom layer first) and ``run.x``. Raises DrapeError
    when a pre-pass fails or the placed garments still intersect."""
    obstacle = run.obstacle
    BV, BF = obstacle.skin
    with run.timed("place_and_prepass"):
        placed, kinds = [], []
        for g in garments:
            offset, kind = placement_offset(g.pattern, g.vertices, obstacle.body, scene=obstacle.scene)
            x = _prepass(run, g, g.vertices + offset)
            placed.append(x)
            kinds.append(kind)
    order = layer_order(garments, placed)
    run.outfit = Outfit.of([garments[i] for i in order], [kinds[i] for i in order])
    run.x = np.concatenate([placed[i] for i in order])
    if has_intersections(run.x, run.outfit.faces, [(BV, BF)]):
        raise DrapeError("the placed garments intersect each other or the body after the pre-pass")


def _prepass(run: DrapeRun, g: Garment, x0: np.ndarray) -> np.ndarray:
    """``g`` placed at ``x0`` freed from the body: its crossing panels separated, pushed
    out of the body, faces still crossing it freed. Where that fails (a panel placed in
    the body, as a network's prediction may be: a skirt through the feet) every panel
    the body touches is moved out whole (``clear_panels``) and it is tried once more;
    the notes say which panels moved. Raises DrapeError with the first failure. (Moving
    panels out first, before any pre-pass, was tried: a predicted skirt whose front
    panel dipped into the belly then had it moved 9.5 cm forward, and it fell off.)"""
    config, obstacle = run.config, run.obstacle
    BV, BF = obstacle.skin

    def free(x: np.ndarray) -> np.ndarray:
        x = separate_panels(x, g.faces, g.face_panel)
        x, _ = push_out_of_body(x, g.faces, BV, BF, clearance=config.clearance, scene=obstacle.scene)
        return free_faces(x, g.faces, BV, BF, clearance=config.clearance, scene=obstacle.scene)

    try:
        return free(x0)
    except RuntimeError as exc:
        first = exc
    x1, moved = clear_panels(x0, g.faces, g.face_panel, obstacle.scene, clearance=config.clearance)
    if moved:
        try:
            x = free(x1)
        except RuntimeError:
            pass
        else:
            run.notes.append(f"{g.pattern.name}: panels placed inside the body moved out before the pre-pass: "
                             + ", ".join(f"{g.panel_names[k]} {100 * t:.1f} cm" for k, t in moved))
            return x
    raise DrapeError(f"pre-pass of {g.pattern.name!r}: {first}") from None


def layer_order(garments: list[Garment], placed: list[np.ndarray]) -> list[int]:
    """The garments' indices, bottom layer first: in the order of ``garment_layers`` (the
    stitch- and face-connected pieces of the placed outfit, lowest first), each garment
    where its lowest piece comes, that is by the height of its lowest point."""
    sizes = [len(x) for x in placed]
    starts = np.cumsum([0] + sizes[:-1])
    faces = np.concatenate([g.faces + o for g, o in zip(garments, starts)])
    pairs = np.concatenate([np.asarray(g.stitch_pairs).reshape(-1, 2) + o for g, o in zip(garments, starts)])
    owner = np.repeat(np.arange(len(garments)), sizes)
    pieces = garment_layers(np.concatenate(placed), faces, pairs)
    return list(dict.fromkeys(int(owner[piece[0]]) for piece in pieces))
