"""``dwnb.drape``: sew a pattern around a body and drape it as the body moves.

The stages, as DressWild describes them (after Dress-1-to-3), each a phase of one
``DrapeRun`` (``run``) on one ``BodyObstacle`` (``obstacle``: the skin and its
proximity scene, built once and moved with the body):

1. mesh the pattern (if a Pattern is given) and place its garment on the body in
   the pattern's design pose (``placement``);
2. push it out of the body with position-based dynamics (``prepass``); both in
   ``outfit.place_and_prepass``, which also orders several garments bottom layer first;
3. sew (``sew``): the solver's zero-rest-length springs pull every stitch pair
   together until the largest gap is under ``sew_gap`` (1 mm), intersection-free
   throughout; several garments are fitted one after another from the bottom layer
   up, each against the body and the layers already fitted;
4. shrink the rest shape of lower garments' waist triangles (``waist``);
5. move the body from the design pose to the target pose over ``pose_seconds``
   (joint rotations slerped), the body a kinematic obstacle, then settle until the
   fastest vertex is slower than ``settle_speed`` (``motion``).

Everything is in metres; the result's report says whether it stayed intersection
free (an exact test), how close the cloth got to the body, the largest strain
and stitch gap, and whether the garment is still on the body.
"""
from __future__ import annotations

import time
from typing import Callable

from dwnb.body import Body, Pose
from dwnb.drape.config import DrapeCancelled, DrapeConfig, DrapeError
from dwnb.drape.motion import move_body, settle
from dwnb.drape.obstacle import BodyObstacle
from dwnb.drape.outfit import Outfit, place_and_prepass
from dwnb.drape.placement import design_pose, garment_kind
from dwnb.drape.run import DrapeRun
from dwnb.drape.sew import sew_layers, start_sewn_solver, weld_after_move
from dwnb.drape.waist import shrink_waists
from dwnb.mesh.garment import Garment, mesh_pattern
from dwnb.mesh.topology import weld_map
from dwnb.pattern import Pattern
from dwnb.stages import DrapeReport, DrapeResult
from dwnb.units import CM

__all__ = ["DrapeCancelled", "DrapeConfig", "DrapeReport", "DrapeResult", "DrapeError", "drape", "repose"]


def drape(pattern_or_garment: Pattern | Garment | list[Pattern | Garment] | tuple[Pattern | Garment, ...],
          body: Body | None = None, pose: str | Pose | None = "walking", config: DrapeConfig = DrapeConfig(),
          progress: Callable[[str, int, int], object] | None = None) -> DrapeResult:
    """Sew and drape one garment (a Pattern or a Garment) or several (a list, fitted
    bottom layer first) on ``body`` (default: dwnb's default body), moving it from
    the garments' design pose to ``pose`` (a name, a Pose, or None to stay).

    progress(stage, step, total) is called as it goes ('sew', 'pose', 'settle');
    returning False cancels (DrapeError). Raises ValueError/TypeError for bad
    input and DrapeError when a stage cannot finish.
    """
    from dwnb.body import make_body

    start = time.perf_counter()
    garments = _as_garments(pattern_or_garment, config.max_edge)
    shape = None if body is None else body.shape
    design_body = make_body(shape, design_pose(garments[0].pattern))
    if pose is None:
        target_pose = design_body.pose if body is None else body.pose
    else:
        target_pose = named_pose_of(pose)

    run = DrapeRun(BodyObstacle(design_body), config, progress, start=start)
    place_and_prepass(run, garments)  # 1-2, the garments bottom layer first
    gap = sew_layers(run)             # 3
    shrink_waists(run)                # 4
    start_sewn_solver(run, fall_back_to_springs=True)
    if move_body(run, shape, target_pose):  # 5
        settle(run)
    weld_after_move(run)
    return run.result(design_body, max_stitch_gap=gap)


def repose(result: DrapeResult, pose: str | Pose, config: DrapeConfig = DrapeConfig(),
           progress: Callable[[str, int, int], object] | None = None) -> DrapeResult:
    """Continues a drape: moves ``result``'s body from its pose to ``pose`` (a name or
    a Pose) with the garment on it, by simulation (the body a kinematic obstacle, as in
    drape's stage 5), then settles. Cheaper than draping again: nothing is placed,
    pre-passed or sewn. The report counts only this continuation's work."""
    target_pose = named_pose_of(pose)
    run = continue_run(result, config, progress, "repose")
    if move_body(run, result.body.shape, target_pose):
        settle(run)
    weld_after_move(run)
    return run.result(result.design_body, max_stitch_gap=result.report.max_stitch_gap)


def continue_run(result: DrapeResult, config: DrapeConfig,
                 progress: Callable[[str, int, int], object] | None = None, caller: str = "repose") -> DrapeRun:
    """A DrapeRun that carries on from a finished drape: ``result``'s garments where they
    ended, welded as they were, on its body, with a solver started over them (velocities
    zero: a drape ends settled). ``repose`` and ``dwnb.drape.animate`` step it on."""
    if result.rest_positions is None:
        raise ValueError(f"{caller}: the result carries no rest shape (made by an older dwnb)")
    run = DrapeRun(BodyObstacle(result.body), config, progress)
    kinds = [garment_kind(g.pattern, float(g.vertices[:, 1].max()) / CM) for g in result.garments]
    run.outfit = Outfit.of(result.garments, kinds, offsets=result.offsets, faces=result.faces,
                           rest=result.rest_positions)
    run.x = result.vertices
    run.weld = result.weld if result.weld is not None else weld_map(len(result.vertices), run.outfit.pairs)
    start_sewn_solver(run)
    return run


def named_pose_of(pose: str | Pose) -> Pose:
    from dwnb.body import named_pose

    return named_pose(pose) if isinstance(pose, str) else pose


def _as_garments(item: Pattern | Garment | list[Pattern | Garment] | tuple[Pattern | Garment, ...],
                 max_edge: float) -> list[Garment]:
    items = list(item) if isinstance(item, (list, tuple)) else [item]
    if not items:
        raise ValueError("pattern_or_garment: nothing to drape")
    out = []
    for it in items:
        if isinstance(it, Pattern):
            out.append(mesh_pattern(it, max_edge=max_edge))
        elif isinstance(it, Garment):
            out.append(it)
        else:
            raise TypeError(f"pattern_or_garment: expected a Pattern or a Garment, got {type(it).__name__}")
    return out
