"""Cloth simulation: a Codim-IPC style, intersection-free implicit solver (C++ core in cpp/cloth/).

Each step minimises the incremental potential (inertia, StVK membrane with strain
limiting, hinge bending, gravity, zero-length springs, the IPC log barrier with a
thickness offset, lagged friction) by projected Newton with a line search that
additive CCD keeps collision-free. Vocabulary, defaults and formulas: docs/cloth.md.

    vertices        #V by 3 float, metres, y up
    faces           #F by 3 int
    rest_positions  #F by 3 by 2 float: each triangle's corners in its flat rest frame, metres
    rest_uv         #V by 2 float: per-vertex flat rest coordinates (an alternative), metres
    obstacles       (V_i, F_i) pairs (or trimesh meshes), merged into one kinematic mesh
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Callable, Optional, cast

import numpy as np
from numpy.typing import ArrayLike

from dwnb import _core
from dwnb.core.arrays import MeshLike
from dwnb.core.arrays import as_indices as _indices
from dwnb.core.arrays import as_points as _points

__all__ = [
    "ClothMaterial",
    "SolverSettings",
    "SolverError",
    "StepFailed",
    "StepFigures",
    "SimulationResult",
    "ClothSolver",
    "skin_carry",
    "simulate",
    "rest_positions_from_uv",
    "rest_positions_from_vertices",
    "has_intersections",
    "square_cloth",
]

_c = _core.cloth

# #S by 2 vertex pairs to be sewn
Seams = np.ndarray | Sequence[Sequence[int]]
# what `obstacles` takes: one (V, F) pair or trimesh mesh, or a sequence of them (or None)
Obstacles = MeshLike | Sequence[MeshLike] | None

# The solver's failures (C++ cpp/cloth/solver_error.hpp). SolverError is a RuntimeError:
# the solver cannot go on from its state (a step starting from an intersecting state).
# StepFailed is a SolverError: a step that could not finish (Newton did not converge
# within max_newton_iterations, the obstacles could not reach their targets within
# max_kinematic_stages, no CCD-safe motion was left); the solver is left as it was before
# the step, so it can be retried (smaller). Bad input raises ValueError.
SolverError = _c.SolverError
StepFailed = _c.StepFailed


@dataclass(frozen=True)
class ClothMaterial:
    """Cotton, as in Codim-IPC's cloth examples (PLATFORM.md)."""

    density: float = 472.6          # kg/m^3
    thickness: float = 0.318e-3     # m; also the contact offset (ipctk's dmin)
    young_modulus: float = 0.821e6  # Pa
    poisson_ratio: float = 0.243
    # J. None: E h^3 / (24 (1 - nu^2)) = 1.17e-6 J for cotton, half the Kirchhoff plate modulus,
    # the discrete-shells hinge constant (docs/cloth.md).
    bending_stiffness: Optional[float] = None
    strain_limit: float = 1.0608    # largest principal stretch; <= 1 turns limiting off
    friction: float = 0.2           # Coulomb coefficient
    # "tension_field": StVK relaxed over compressions (no membrane energy in compression,
    # bending alone resists buckling; convex, so Newton needs ~3x fewer iterations; docs/cloth.md),
    # or "stvk" (the full energy, compression too)
    membrane: str = "tension_field"

    def resolved_bending_stiffness(self) -> float:
        if self.bending_stiffness is not None:
            return float(self.bending_stiffness)
        return self.young_modulus * self.thickness**3 / (24 * (1 - self.poisson_ratio**2))


@dataclass(frozen=True)
class SolverSettings:
    dt: float = 0.04                      # s, Codim-IPC's cloth step
    gravity: tuple = (0.0, -9.81, 0.0)    # m/s^2, y up
    dhat: float = 1e-3                    # m, barrier activation beyond the thickness
    self_collision: bool = True
    newton_tolerance: float = 1e-3        # m/s: converged when |p|_inf / dt is below it (always sufficient)
    # Convergence (docs/cloth.md): Newton also stops when the decrement's RMS velocity
    # sqrt(-g.p / free mass) / dt is below newton_tolerance and |p|_inf / dt is below
    # newton_relative_tolerance * the scene's bounding-box diagonal (IPC's eps_d), or after stall_iterations full steps in a
    # row whose relative energy decrease is below stall_relative_decrease with the same
    # contacts. strict_convergence=True keeps only the |p|_inf test (the old rule).
    strict_convergence: bool = False
    newton_relative_tolerance: float = 1e-2  # 1/s (times the bounding-box diagonal, m)
    stall_iterations: int = 3             # 0 turns the stall test off
    stall_relative_decrease: float = 1e-9
    max_newton_iterations: int = 500      # per kinematic stage; more raises StepFailed
    friction_velocity: float = 1e-3       # m/s, eps_v of the smoothed static friction
    spring_stiffness: float = 1000.0      # N/m per spring (Codim-IPC's stitch stiffness)
    max_kinematic_stages: int = 64        # CCD-safe parts an obstacle's step motion may be split into; more raises StepFailed
    ccd_eta: float = 0.9                  # additive CCD's conservative rescaling
    # the exact intersection test (and the thickness check) at the start of every step: off by
    # default, since CCD keeps every step intersection-free from an intersection-free start
    # (checked at construction and set_state); drapes and dataset samples certify their end
    # state with the exact test instead (docs/cloth.md, "The solver", 1)
    check_intersections: bool = False
    # sparse Cholesky of the Newton system: "auto" (CHOLMOD supernodal when dwnb was built
    # with it and the BLAS is optimised, e.g. OpenBLAS, else Eigen's SimplicialLDLT), "ldlt",
    # "cholmod" (supernodal) or "cholmod_simplicial"
    linear_solver: str = "auto"
    reuse_symbolic: bool = True           # keep the symbolic analysis while the sparsity pattern is unchanged
    # solve each Newton system by conjugate gradients preconditioned by the last factorisation
    # first, refactorising only when PCG misses pcg_tolerance (relative residual) in
    # pcg_max_iterations; off by default: in contact the barrier Hessians change too much
    # between iterations for it to pay (docs/benchmarks.md, "Linear solve, tolerances ...")
    reuse_factorization: bool = False
    pcg_max_iterations: int = 12
    pcg_tolerance: float = 1e-4
    # OpenBLAS threads CHOLMOD's BLAS may use (0: as the process has it); one spins less beside
    # the assembly's threads (docs/benchmarks.md)
    blas_threads: int = 1
    # CHOLMOD's fill-reducing ordering: "auto" (its default: AMD, METIS where AMD fills badly),
    # "amd", "metis" or "nesdis"
    cholesky_ordering: str = "auto"
    exact_hessian_first: bool = False     # try the exact Hessian first (projection only when not PD); rarely PD for cloth in contact
    # Kinematic vertices near the cloth as unknowns of the Newton solve, pulled to their targets by an
    # augmented Lagrangian (IPC; docs/cloth.md, "Moving obstacles"); off: CCD-limited stages only
    kinematic_in_newton: bool = True
    max_al_updates: int = 12              # multiplier updates before the staged motion takes over
    al_reach: float = 0.999               # the motion is done when every unknown has made this fraction of it
    al_stiffness: float = 1e5             # initial penalty (times the average vertex mass), doubled on slow progress


@dataclass(frozen=True)
class StepFigures:
    """What one step did and cost (times in seconds, distances in metres)."""

    newton_iterations: int
    ccd_limited_steps: int
    line_search_halvings: int
    kinematic_stages: int
    carried_stages: int        # of those, stages that carried the cloth in contact along with the obstacle
    al_updates: int            # multiplier updates of the kinematic motion solved inside Newton
    al_vertices: int           # kinematic vertices that were unknowns of the Newton solve
    staged_fallbacks: int      # 1 when the motion fell back to CCD-limited stages
    symbolic_analyses: int
    factorizations: int        # numeric factorisations (the other Newton systems were solved by PCG)
    pcg_iterations: int        # conjugate-gradient iterations preconditioned by an earlier factorisation
    projected_iterations: int
    decrement_stops: int       # Newton solves of this step ended by the decrement test
    stall_stops: int           # ... by the stall test
    num_contacts: int
    min_distance: float
    max_strain: float
    max_speed: float
    kappa: float
    energy: float
    time_assembly: float
    time_solve: float
    time_factorization: float  # of time_solve: analyses and factorisations
    time_analysis: float       # of time_factorization: the symbolic analyses
    time_broad_phase: float
    time_ccd: float
    time_total: float

    @classmethod
    def _from_core(cls, s) -> "StepFigures":
        return cls(**{f.name: getattr(s, f.name) for f in fields(cls)})


@dataclass(frozen=True)
class SimulationResult:
    frames: np.ndarray                   # (#steps done, #V, 3) cloth positions after each step
    steps: tuple                         # StepFigures per step
    cancelled: bool = False
    velocities: Optional[np.ndarray] = field(default=None, repr=False)  # (#V, 3) at the end

    @property
    def positions(self) -> np.ndarray:
        return self.frames[-1]


def _merge_obstacles(obstacles: Obstacles) -> tuple[np.ndarray, np.ndarray]:
    if obstacles is None:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    one = (hasattr(obstacles, "vertices") and hasattr(obstacles, "faces")) or (
        isinstance(obstacles, tuple) and len(obstacles) == 2 and np.asarray(obstacles[1]).ndim == 2)
    # the tests above tell one mesh from a sequence of them (a (V, F) pair is both); each mesh is
    # duck-typed below (``vertices`` and ``faces`` attributes, else a pair)
    meshes: Sequence[Any] = [obstacles] if one else cast(Sequence[Any], obstacles)
    Vs, Fs, offset = [], [], 0
    for i, ob in enumerate(meshes):
        V, F = (ob.vertices, ob.faces) if hasattr(ob, "vertices") else ob
        V = _points(V, f"obstacles[{i}].vertices")
        F = _indices(F, f"obstacles[{i}].faces", 3)
        if len(V) == 0 or len(F) == 0:
            raise ValueError(f"obstacles[{i}]: empty mesh")
        Vs.append(V)
        Fs.append(F + offset)
        offset += len(V)
    if not Vs:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.concatenate(Vs), np.concatenate(Fs)


def rest_positions_from_uv(faces: ArrayLike, uv: ArrayLike) -> np.ndarray:
    """(#F, 3, 2) rest corners from per-vertex flat coordinates uv (#V, 2), metres."""
    F = _indices(faces, "faces", 3)
    uv = _points(uv, "rest_uv", 2)
    if F.size and F.max() >= len(uv):
        raise ValueError(f"rest_uv: has {len(uv)} rows but faces index vertex {int(F.max())}")
    return np.ascontiguousarray(uv[F])


def rest_positions_from_vertices(vertices: ArrayLike, faces: ArrayLike) -> np.ndarray:
    """(#F, 3, 2) rest corners that make the current 3D triangles their own rest shape."""
    V = _points(vertices, "vertices")
    F = _indices(faces, "faces", 3)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e1 = b - a
    l1 = np.linalg.norm(e1, axis=1)
    u = e1 / np.where(l1 > 0, l1, 1)[:, None]
    ac = c - a
    x = np.einsum("ij,ij->i", ac, u)
    y = np.linalg.norm(ac - x[:, None] * u, axis=1)
    out = np.zeros((len(F), 3, 2))
    out[:, 1, 0] = l1
    out[:, 2, 0] = x
    out[:, 2, 1] = y
    return out


def square_cloth(resolution: int, size: float = 1.0, height: float = 0.0,
                 center: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A flat square cloth in the y = height plane: (vertices (n*n, 3), faces, rest_uv (n*n, 2)) with
    `resolution` = n vertices per side, alternating diagonals."""
    n = int(resolution)
    if n < 2:
        raise ValueError(f"resolution: expected >= 2 vertices per side, got {resolution}")
    s = np.linspace(-size / 2, size / 2, n)
    X, Z = np.meshgrid(s, s, indexing="ij")
    uv = np.stack([X.ravel(), Z.ravel()], axis=1)
    V = np.stack([X.ravel() + center[0], np.full(n * n, height), Z.ravel() + center[1]], axis=1)
    faces = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1
            if (i + j) % 2:
                faces += [(a, d, b), (b, d, c)]  # normals up (+y)
            else:
                faces += [(a, c, b), (a, d, c)]
    return V, np.array(faces, dtype=np.int64), uv


def first_intersection(vertices: ArrayLike, faces: ArrayLike, obstacles: Obstacles = None,
                       self_intersections: bool = True, seams: Seams | None = None) -> tuple[int, int]:
    """(cloth face, other face) of one intersecting pair, or (-1, -1); other faces from
    #F on are obstacle faces (in the order of ``obstacles``, offsets added). seams:
    optional #S by 2 vertex pairs to be sewn; faces touching the two sides of a seam
    count as adjacent (as the solver treats them), without moving any vertex."""
    V = _points(vertices, "vertices")
    F = _indices(faces, "faces", 3)
    OV, OF = _merge_obstacles(obstacles)
    rep = None
    if seams is not None and len(seams):
        from dwnb.mesh.topology import weld_map

        rep = np.ascontiguousarray(weld_map(len(V), _indices(seams, "seams", 2)), dtype=np.int64)
    a, b = _c.find_intersection(V, F, OV, OF, self_intersections, rep)
    return int(a), int(b)


def has_intersections(vertices: ArrayLike, faces: ArrayLike, obstacles: Obstacles = None,
                      self_intersections: bool = True, seams: Seams | None = None) -> bool:
    """Exact test (CGAL predicates): does the cloth cross itself (faces sharing a vertex
    excepted) or an obstacle? ``seams`` as for first_intersection."""
    return first_intersection(vertices, faces, obstacles, self_intersections, seams)[1] >= 0


_MEMBRANE_MODELS = {"stvk": _c.MembraneModel.StVK, "tension_field": _c.MembraneModel.TensionField}
_ORDERINGS = {"auto": 0, "amd": 1, "metis": 2, "nesdis": 3}
_LINEAR_SOLVERS = {"auto": _c.LinearSolverKind.Auto, "ldlt": _c.LinearSolverKind.SimplicialLDLT,
                   "cholmod": _c.LinearSolverKind.Cholmod, "cholmod_simplicial": _c.LinearSolverKind.CholmodSimplicial}


def _material(m: ClothMaterial):
    core = _c.ClothMaterial()
    for f in fields(m):
        if f.name == "membrane":
            if m.membrane not in _MEMBRANE_MODELS:
                raise ValueError(f"membrane: expected one of {sorted(_MEMBRANE_MODELS)}, got {m.membrane!r}")
            core.membrane_model = _MEMBRANE_MODELS[m.membrane]
        elif f.name == "bending_stiffness":
            core.bending_stiffness = m.resolved_bending_stiffness()
        else:
            setattr(core, f.name, float(getattr(m, f.name)))
    return core


def _settings(s: SolverSettings):
    core = _c.SolverSettings()
    for f in fields(s):
        v = getattr(s, f.name)
        if f.name == "gravity":
            g = np.asarray(v, dtype=np.float64)
            if g.shape != (3,):
                raise ValueError(f"gravity: expected 3 components, got shape {g.shape}")
            v = tuple(float(x) for x in g)
        if f.name == "linear_solver":
            if v not in _LINEAR_SOLVERS:
                raise ValueError(f"linear_solver: expected one of {sorted(_LINEAR_SOLVERS)}, got {v!r}")
            if v.startswith("cholmod") and not _c.cholmod_available():
                raise ValueError("linear_solver: 'cholmod' requested but dwnb was built without CHOLMOD "
                                 "(install libsuitesparse-dev and rebuild)")
            v = _LINEAR_SOLVERS[v]
        if f.name == "cholesky_ordering":
            if v not in _ORDERINGS:
                raise ValueError(f"cholesky_ordering: expected one of {list(_ORDERINGS)}, got {v!r}")
            v = _ORDERINGS[v]
        setattr(core, f.name, v)
    return core


class ClothSolver:
    """Steps one cloth mesh against kinematic obstacles and itself.

    Bad input (an empty mesh, NaN, a degenerate rest triangle, an intersecting start
    or one closer than the thickness) raises ValueError naming what is wrong; a step
    that cannot finish within the iteration caps raises StepFailed (a SolverError, a
    RuntimeError) and leaves the solver as it was before the step.
    """

    def __init__(self, vertices: ArrayLike, faces: ArrayLike, rest_positions: ArrayLike | None = None, *,
                 rest_uv: ArrayLike | None = None, velocities: ArrayLike | None = None, fixed: ArrayLike | None = None,
                 springs: ArrayLike | None = None, obstacles: Obstacles = None,
                 material: ClothMaterial = ClothMaterial(), settings: SolverSettings = SolverSettings()) -> None:
        V = _points(vertices, "vertices")
        F = _indices(faces, "faces", 3)
        if len(V) == 0 or len(F) == 0:
            raise ValueError(f"vertices, faces: empty cloth mesh ({len(V)} vertices, {len(F)} faces)")
        if rest_positions is not None and rest_uv is not None:
            raise ValueError("rest_positions, rest_uv: give one, not both")
        if rest_uv is not None:
            R = rest_positions_from_uv(F, rest_uv)
        elif rest_positions is not None:
            R = np.asarray(rest_positions, dtype=np.float64)
            if R.shape != (len(F), 3, 2):
                raise ValueError(f"rest_positions: expected shape ({len(F)}, 3, 2), got {R.shape}")
            R = np.ascontiguousarray(R)
        else:
            R = rest_positions_from_vertices(V, F)
        vel = None if velocities is None else _points(velocities, "velocities")
        if vel is not None and vel.shape != V.shape:
            raise ValueError(f"velocities: expected shape {V.shape}, got {vel.shape}")
        fixed_ = _indices([] if fixed is None else fixed, "fixed", 1)
        springs_ = _indices(np.zeros((0, 2), dtype=np.int64) if springs is None else springs, "springs", 2)
        OV, OF = _merge_obstacles(obstacles)
        self.material = material
        self.settings = settings
        self._num_fixed = len(fixed_)
        self._core = _c.ClothSolver(V, F, R, vel, fixed_, springs_, OV, OF, _material(material), _settings(settings))
        self.faces = F

    @property
    def positions(self) -> np.ndarray:
        return self._core.positions()

    @property
    def velocities(self) -> np.ndarray:
        return self._core.velocities()

    @property
    def obstacle_positions(self) -> np.ndarray:
        return self._core.obstacle_positions()

    @property
    def masses(self) -> np.ndarray:
        return self._core.masses()

    @property
    def newton_tolerance(self) -> float:
        """m/s, the Newton tolerance of the steps from now on (``settings.newton_tolerance`` at
        first): loosen it for intermediate steps, restore it for the last ones."""
        return float(self._core.newton_tolerance)

    @newton_tolerance.setter
    def newton_tolerance(self, value: float) -> None:
        self._core.newton_tolerance = float(value)

    @property
    def friction(self) -> float:
        """The Coulomb coefficient of the steps from now on (``material.friction`` at first;
        0 turns friction off): ``dwnb.drape`` retries a pose step without it where friction
        holds the garment at its strain limit against the moving body."""
        return float(self._core.friction)

    @friction.setter
    def friction(self, value: float) -> None:
        self._core.friction = float(value)

    def set_state(self, positions: ArrayLike, velocities: ArrayLike | None = None) -> None:
        self._core.set_state(_points(positions, "positions"), None if velocities is None else _points(velocities, "velocities"))

    def min_distance(self) -> float:
        """Smallest distance over contact pairs within thickness + dhat now (inf if none)."""
        return self._core.current_min_distance()

    def collision_free_step(self, dx_cloth: ArrayLike, dx_obstacles: ArrayLike | None = None) -> float:
        """The largest alpha in [0, 1] (additive CCD, conservative) such that moving the cloth by alpha dx_cloth
        (#V, 3) and the obstacles by alpha dx_obstacles (#O, 3) keeps every pair farther than the thickness."""
        dx = _points(dx_cloth, "dx_cloth")
        do = None if dx_obstacles is None else _points(dx_obstacles, "dx_obstacles")
        return self._core.collision_free_step(dx, do)

    def step(self, obstacle_vertices: ArrayLike | None = None, fixed_positions: ArrayLike | None = None,
             carry: ArrayLike | None = None) -> StepFigures:
        """One time step; obstacle_vertices (#O, 3) and fixed_positions (#fixed, 3) are where the kinematic
        vertices are at its end (None: where they are now). carry (#V, 3), optional: a motion of the
        cloth over the step that goes with the obstacles' (see ``skin_carry``); a kinematic stage that
        CCD cuts short tries it alongside its own motion, so cloth riding on a moving body moves with it
        instead of being pushed a barrier's width at a time."""
        ov = None if obstacle_vertices is None else _points(obstacle_vertices, "obstacle_vertices")
        fp = None if fixed_positions is None else _points(fixed_positions, "fixed_positions")
        cv = None if carry is None else _points(carry, "carry")
        return StepFigures._from_core(self._core.step(ov, fp, cv))

    def simulate(self, num_steps: int, obstacle_frames: ArrayLike | None = None, fixed_frames: ArrayLike | None = None,
                 progress: Optional[Callable[[int, StepFigures], Optional[bool]]] = None) -> SimulationResult:
        """num_steps steps, the GIL released. obstacle_frames (#steps, #O, 3), fixed_frames (#steps, #fixed, 3).
        progress(step, figures) is called after every step; returning False cancels (result.cancelled)."""
        def frames(a, name, rows):
            if a is None:
                return None
            a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
            if a.shape != (num_steps, rows, 3):
                raise ValueError(f"{name}: expected shape ({num_steps}, {rows}, 3), got {a.shape}")
            if not np.isfinite(a).all():
                raise ValueError(f"{name}: not finite")
            return a
        of = frames(obstacle_frames, "obstacle_frames", len(self.obstacle_positions))
        ff = frames(fixed_frames, "fixed_frames", self._num_fixed)
        cb = None
        if progress is not None:
            def cb(step, stats):
                return progress(step, StepFigures._from_core(stats)) is not False
        out, stats, cancelled = self._core.simulate(int(num_steps), of, ff, cb)
        return SimulationResult(frames=out, steps=tuple(StepFigures._from_core(s) for s in stats),
                                cancelled=bool(cancelled), velocities=self.velocities)


def simulate(vertices: ArrayLike, faces: ArrayLike, num_steps: int, *, rest_positions: ArrayLike | None = None,
             rest_uv: ArrayLike | None = None, velocities: ArrayLike | None = None, fixed: ArrayLike | None = None,
             springs: ArrayLike | None = None, obstacles: Obstacles = None, obstacle_frames: ArrayLike | None = None,
             fixed_frames: ArrayLike | None = None, material: ClothMaterial = ClothMaterial(),
             settings: SolverSettings = SolverSettings(),
             progress: Callable[[int, StepFigures], bool | None] | None = None) -> SimulationResult:
    """Builds a ClothSolver and runs num_steps steps (see ClothSolver.simulate)."""
    solver = ClothSolver(vertices, faces, rest_positions, rest_uv=rest_uv, velocities=velocities, fixed=fixed,
                         springs=springs, obstacles=obstacles, material=material, settings=settings)
    return solver.simulate(num_steps, obstacle_frames, fixed_frames, progress)


def skin_carry(cloth_vertices: ArrayLike, obstacle_vertices: ArrayLike, obstacle_faces: ArrayLike,
               obstacle_target: ArrayLike, near: float = 0.01,
               far: float = 0.04) -> np.ndarray:
    """A motion of the cloth (#V, 3) that goes with an obstacle moving from
    ``obstacle_vertices`` to ``obstacle_target`` (same faces): each cloth vertex takes the
    motion of its closest point on the obstacle, in full within ``near`` (m) of it, fading
    linearly to none at ``far``, unless that would bring it closer to the moved obstacle
    than it is now (a vertex caught between two parts closing on it). This is the
    garment skinned to the body by proximity: a hint for ``ClothSolver.step(carry=...)``,
    which checks it with CCD like any motion."""
    from dwnb.core.proximity import closest_points

    x = _points(cloth_vertices, "cloth_vertices")
    V0 = _points(obstacle_vertices, "obstacle_vertices")
    V1 = _points(obstacle_target, "obstacle_target")
    if V0.shape != V1.shape:
        raise ValueError(f"obstacle_target: expected shape {V0.shape}, got {V1.shape}")
    F = np.asarray(obstacle_faces, dtype=np.int64)
    if not far > near >= 0:
        raise ValueError(f"skin_carry: need far > near >= 0, got near={near}, far={far}")
    cp = closest_points(V0, F, x)
    corners = F[cp.face_ids]
    motion = np.einsum("nk,nkj->nj", cp.barycentrics, (V1 - V0)[corners])
    w = np.clip((far - cp.distances) / (far - near), 0.0, 1.0)
    motion *= w[:, None]
    # Where riding along would bring a vertex closer to the moved obstacle than it is now
    # (cloth under an arm carried towards the torso: a pinch), it is not carried; the
    # solver's contacts move it instead.
    after = closest_points(V1, F, x + motion).distances
    motion[after < 0.9 * cp.distances] = 0.0
    return motion
