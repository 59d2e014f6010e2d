"""A drape's settings (DrapeConfig) and its errors (DrapeError, DrapeCancelled)."""
from __future__ import annotations

from dataclasses import dataclass, field

from dwnb.core.cloth import ClothMaterial, SolverSettings
from dwnb.errors import Cancelled

__all__ = ["DrapeCancelled", "DrapeConfig", "DrapeError"]


class DrapeError(RuntimeError):
    """Draping could not be done as asked (the message says which stage and why)."""


class DrapeCancelled(DrapeError, Cancelled):
    """A drape's progress callback returned False (a Cancelled of stage "drape")."""

    def __init__(self, message: str):
        Cancelled.__init__(self, "drape", message)


@dataclass(frozen=True)
class DrapeConfig:
    """Settings of a drape, with the reasons for their defaults.

    max_edge       cm, meshing resolution when a Pattern is given (2 cm: ~2-5k vertices a garment)
    clearance      m, gap the pre-pass leaves between cloth and body (above the barrier's reach)
    sew_gap        m, a seam counts as sewn when every stitch pair is closer than this
    max_sew_steps  sewing steps before giving up (each step is dt long)
    weld_gap       m, when the springs stop closing the seams (no 2% progress in 5 steps) and
                   every gap is below this, the stitch pairs are welded (merged at their
                   mean) if that leaves the garment intersection-free and within the
                   strain limit; coarse corners where four panels meet (armpits, crotch)
                   otherwise stay a few mm open against the strain limit
    max_open_gap   m, the largest gap seams left to the springs (welding blocked) may keep
    allow_partial_pose  keep the garment where it got when the solver cannot carry it all
                   the way to the target pose (the notes say how far), instead of an error
    max_pose_split a pose step the solver cannot take is taken as two half steps, each of
                   them likewise, down to this many levels (2: quarter steps)
    frictionless_retry  a pose step that fails even at the smallest split is tried once more
                   without friction (the body then slides under the garment instead of
                   dragging it against its strain limit; the notes count such steps), and
                   so is a sewing step Newton cannot finish (the notes say so)
    pose_seconds   s, how long the body takes from the design pose to the target pose
    intermediate_tolerance  m/s, the Newton tolerance of the sewing and pose steps,
                   whose states only lead to the final one; the settle steps use
                   settings.newton_tolerance (docs/drape.md, "Tolerances")
    settle_speed   m/s, the drape is at rest when no vertex moves faster
    max_settle_steps
    waist_band     m, lower garments: triangles this far below the waist line grip
    waist_factor   rest-shape scale of those triangles (0.95: 5% tighter, inside the strain limit)
    keep_frames    keep every step's positions in the result
    """

    max_edge: float = 2.0
    clearance: float = 0.004
    sew_gap: float = 1e-3
    max_sew_steps: int = 60
    weld_gap: float = 0.01
    max_open_gap: float = 2e-3
    allow_partial_pose: bool = False
    max_pose_split: int = 2
    frictionless_retry: bool = True
    pose_seconds: float = 1.0
    # measured on the tee (docs/benchmarks.md, "Intermediate tolerance"): 1e-2 m/s moved the
    # settled garment by 0.49 mm on average (95th percentile 0.83 mm) but took 7% more
    # Newton iterations (the kinematic motion's augmented Lagrangian then needs more
    # multiplier updates), so the default is the strict tolerance
    intermediate_tolerance: float = 1e-3
    settle_speed: float = 0.01
    max_settle_steps: int = 50
    waist_band: float = 0.04
    waist_factor: float = 0.95
    keep_frames: bool = False
    material: ClothMaterial = field(default_factory=ClothMaterial)
    # Stitch springs 20x Codim-IPC's 1000 N/m: at 1 N/mm the corners where three or four
    # panels meet (armpits, shoulder points) stayed 5-9 mm open against the strain limit
    # on a tee meshed at 8 cm; at 20 N/mm they close to under 2 mm and are then welded.
    settings: SolverSettings = field(default_factory=lambda: SolverSettings(spring_stiffness=2e4))
