# Generated from the built extension by nanobind's stubgen; regenerate after changing the bindings:
#   python -m nanobind.stubgen -m dwnb._core -r -O dwnb
"""Codim-IPC style cloth solver (cpp/cloth)"""

from collections.abc import Callable, Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray


def point_triangle_distance(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], order: int = 2) -> tuple:
    """
    x  (4, 3): p, t0, t1, t2. Returns (d^2, gradient (12,), hessian (12, 12), type)
    """

def edge_edge_distance(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], order: int = 2) -> tuple:
    """x  (4, 3): ea0, ea1, eb0, eb1. Returns (d^2, gradient, hessian, type)"""

def point_edge_distance(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], order: int = 2) -> tuple:
    """x  (3, 3): p, e0, e1. Returns (d^2, gradient (9,), hessian (9, 9), 0)"""

def barrier(s: float, shat: float) -> float: ...

def cholmod_available() -> bool:
    """whether this build has CHOLMOD (else SimplicialLDLT only)"""

def optimized_blas_loaded() -> bool:
    """
    whether the process's BLAS is OpenBLAS, MKL or BLIS (linear_solver='auto' then picks CHOLMOD supernodal)
    """

def barrier_first_derivative(s: float, shat: float) -> float: ...

def barrier_second_derivative(s: float, shat: float) -> float: ...

def contact_potential(kind: str, x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], dhat: float, dmin: float, eps_x: float = 0.0, order: int = 2) -> tuple:
    """
    m * b(d^2 - dmin^2, 2 dmin dhat + dhat^2) of one stencil: (value, gradient (12,), hessian (12, 12), distance)
    """

def edge_edge_mollifier(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], eps_x: float, order: int = 2) -> tuple: ...

def membrane_energy(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], rest: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], young_modulus: float, poisson_ratio: float, thickness: float, strain_limit: float, project: bool = False, order: int = 2, model: int = 0) -> tuple: ...

def max_stretch(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], rest: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)]) -> float: ...

def bending_energy(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], rest_lengths: Sequence[float], stiffness: float, order: int = 2) -> tuple:
    """
    x (4, 3): e0, e1, o0, o1; rest_lengths: |e0e1|, |e0o0|, |e1o0|, |e0o1|, |e1o1|
    """

def spring_energy(x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], stiffness: float, order: int = 2) -> tuple: ...

def friction_potential(dx: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], weights: Sequence[float], normal: Sequence[float], normal_force: float, mu: float, eps: float, order: int = 2) -> tuple: ...

def additive_ccd(kind: str, x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], dx: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], dmin: float, tmax: float = 1.0, eta: float = 0.9) -> float:
    """
    time of impact in [0, tmax] (or inf) of the stencil moving from x to x + dx, keeping distance > dmin
    """

def find_intersection(vertices: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], faces: Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], obstacle_vertices: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], obstacle_faces: Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], self_test: bool = True, rep: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)] | None = None) -> tuple:
    """
    exact test; (cloth face, other face) of one intersecting pair, or (-1, -1). Other faces >= #F are obstacle faces.
    """

class ClothMaterial:
    def __init__(self) -> None: ...

    @property
    def density(self) -> float: ...

    @density.setter
    def density(self, arg: float, /) -> None: ...

    @property
    def thickness(self) -> float: ...

    @thickness.setter
    def thickness(self, arg: float, /) -> None: ...

    @property
    def young_modulus(self) -> float: ...

    @young_modulus.setter
    def young_modulus(self, arg: float, /) -> None: ...

    @property
    def poisson_ratio(self) -> float: ...

    @poisson_ratio.setter
    def poisson_ratio(self, arg: float, /) -> None: ...

    @property
    def bending_stiffness(self) -> float: ...

    @bending_stiffness.setter
    def bending_stiffness(self, arg: float, /) -> None: ...

    @property
    def strain_limit(self) -> float: ...

    @strain_limit.setter
    def strain_limit(self, arg: float, /) -> None: ...

    @property
    def friction(self) -> float: ...

    @friction.setter
    def friction(self, arg: float, /) -> None: ...

    @property
    def membrane_model(self) -> int: ...

    @membrane_model.setter
    def membrane_model(self, arg: int, /) -> None: ...

class SolverSettings:
    def __init__(self) -> None: ...

    @property
    def dt(self) -> float: ...

    @dt.setter
    def dt(self, arg: float, /) -> None: ...

    @property
    def gravity(self) -> list[float]: ...

    @gravity.setter
    def gravity(self, arg: Sequence[float], /) -> None: ...

    @property
    def dhat(self) -> float: ...

    @dhat.setter
    def dhat(self, arg: float, /) -> None: ...

    @property
    def self_collision(self) -> bool: ...

    @self_collision.setter
    def self_collision(self, arg: bool, /) -> None: ...

    @property
    def newton_tolerance(self) -> float: ...

    @newton_tolerance.setter
    def newton_tolerance(self, arg: float, /) -> None: ...

    @property
    def strict_convergence(self) -> bool: ...

    @strict_convergence.setter
    def strict_convergence(self, arg: bool, /) -> None: ...

    @property
    def newton_relative_tolerance(self) -> float: ...

    @newton_relative_tolerance.setter
    def newton_relative_tolerance(self, arg: float, /) -> None: ...

    @property
    def stall_iterations(self) -> int: ...

    @stall_iterations.setter
    def stall_iterations(self, arg: int, /) -> None: ...

    @property
    def stall_relative_decrease(self) -> float: ...

    @stall_relative_decrease.setter
    def stall_relative_decrease(self, arg: float, /) -> None: ...

    @property
    def max_newton_iterations(self) -> int: ...

    @max_newton_iterations.setter
    def max_newton_iterations(self, arg: int, /) -> None: ...

    @property
    def max_step_seconds(self) -> float: ...

    @max_step_seconds.setter
    def max_step_seconds(self, arg: float, /) -> None: ...

    @property
    def friction_velocity(self) -> float: ...

    @friction_velocity.setter
    def friction_velocity(self, arg: float, /) -> None: ...

    @property
    def spring_stiffness(self) -> float: ...

    @spring_stiffness.setter
    def spring_stiffness(self, arg: float, /) -> None: ...

    @property
    def max_kinematic_stages(self) -> int: ...

    @max_kinematic_stages.setter
    def max_kinematic_stages(self, arg: int, /) -> None: ...

    @property
    def ccd_eta(self) -> float: ...

    @ccd_eta.setter
    def ccd_eta(self, arg: float, /) -> None: ...

    @property
    def check_intersections(self) -> bool: ...

    @check_intersections.setter
    def check_intersections(self, arg: bool, /) -> None: ...

    @property
    def linear_solver(self) -> int: ...

    @linear_solver.setter
    def linear_solver(self, arg: int, /) -> None: ...

    @property
    def reuse_symbolic(self) -> bool: ...

    @reuse_symbolic.setter
    def reuse_symbolic(self, arg: bool, /) -> None: ...

    @property
    def exact_hessian_first(self) -> bool: ...

    @exact_hessian_first.setter
    def exact_hessian_first(self, arg: bool, /) -> None: ...

class StepStats:
    @property
    def newton_iterations(self) -> int: ...

    @property
    def ccd_limited_steps(self) -> int: ...

    @property
    def line_search_halvings(self) -> int: ...

    @property
    def kinematic_stages(self) -> int: ...

    @property
    def carried_stages(self) -> int: ...

    @property
    def symbolic_analyses(self) -> int: ...

    @property
    def projected_iterations(self) -> int: ...

    @property
    def decrement_stops(self) -> int: ...

    @property
    def stall_stops(self) -> int: ...

    @property
    def num_contacts(self) -> int: ...

    @property
    def min_distance(self) -> float: ...

    @property
    def max_strain(self) -> float: ...

    @property
    def max_speed(self) -> float: ...

    @property
    def kappa(self) -> float: ...

    @property
    def energy(self) -> float: ...

    @property
    def time_assembly(self) -> float: ...

    @property
    def time_solve(self) -> float: ...

    @property
    def time_broad_phase(self) -> float: ...

    @property
    def time_ccd(self) -> float: ...

    @property
    def time_total(self) -> float: ...

class ClothSolver:
    def __init__(self, vertices: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], faces: Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], rest_positions: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], velocities: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None, fixed: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)], springs: Annotated[NDArray[numpy.int64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], obstacle_vertices: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], obstacle_faces: Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], material: ClothMaterial, settings: SolverSettings) -> None: ...

    def step(self, obstacle_vertices: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, fixed_positions: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, carry: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None = None) -> StepStats: ...

    def simulate(self, num_steps: int, obstacle_frames: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, fixed_frames: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, callback: Callable | None) -> tuple:
        """
        returns (frames (#done, #V, 3), [StepStats], cancelled); callback(step, stats) -> False cancels
        """

    def positions(self) -> NDArray[numpy.float64]: ...

    def velocities(self) -> NDArray[numpy.float64]: ...

    def obstacle_positions(self) -> NDArray[numpy.float64]: ...

    def masses(self) -> NDArray[numpy.float64]: ...

    def dof_map(self) -> NDArray[numpy.int64]: ...

    @property
    def num_dofs(self) -> int: ...

    @property
    def kappa(self) -> float: ...

    @property
    def num_friction_stencils(self) -> int: ...

    def current_min_distance(self) -> float: ...

    def collision_free_step(self, dx_cloth: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], dx_obstacles: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None) -> float: ...

    def time_contact_iteration(self, dx_cloth: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]) -> dict:
        """
        benchmark: seconds of each part of one iteration's contact work (kappa = 1)
        """

    def set_state(self, positions: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], velocities: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None) -> None: ...

    def begin_step_for_testing(self, kappa: float) -> None: ...

    def incremental_potential(self, x: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], order: int = 2, project: bool = False) -> tuple:
        """
        (energy, gradient (#dofs,), rows, cols, values): the Hessian's triplets (duplicates sum)
        """
