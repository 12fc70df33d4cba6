"""Static equilibrium under gravity with wall contact (the initial state, model.md §8).

Solves, on the free DOFs of the full finite element model,

    f_int(Q) − F_g − F_wall(Q) = 0,

with the nonlinear elastic force of :func:`drillsim.element.internal_force` and the penalty
wall force of :mod:`drillsim.contact` (no velocity, so no damping or friction), by Newton's
method with the tangent [K] + K_wall(Q) and a backtracking line search. The start is the
pipe lying on the wall, w = −gap at the interior nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .assembly import FiniteElementModel
from .contact import wall_constants, wall_forces, wall_stiffness_blocks
from .element import DOFS_PER_NODE, V, W, internal_force


class StaticSolveError(RuntimeError):
    """The static equilibrium iteration did not converge."""


@dataclass(frozen=True)
class StaticState:
    """Static equilibrium of the pipe in the borehole.

    Attributes
    ----------
    displacement : ndarray, shape (n_dofs,)
        Q0, m and rad.
    contact_force : ndarray, shape (n_nodes,)
        Normal wall force F_n at each node, N (≤ 0: the wall pushes the pipe inwards).
    iterations : int
        Newton iterations used.
    residual : float
        Final residual norm relative to the weight.
    """

    displacement: np.ndarray
    contact_force: np.ndarray
    iterations: int
    residual: float


def _residual(model: FiniteElementModel, q: np.ndarray, constants: np.ndarray):
    f_int = np.empty_like(q)
    internal_force(q, model.element_length, model.section.as_array(), f_int)
    wall = np.zeros_like(q)
    normal = np.zeros(model.n_nodes)
    wall_forces(q, np.zeros_like(q), constants, wall, normal)
    return f_int - model.gravity_load - wall, normal


def _wall_tangent(model: FiniteElementModel, q: np.ndarray) -> sp.csr_matrix:
    v, w = q[V::DOFS_PER_NODE], q[W::DOFS_PER_NODE]
    blocks = wall_stiffness_blocks(v, w, model.parameters)
    nodes = np.arange(model.n_nodes)
    dofs = np.stack([DOFS_PER_NODE * nodes + V, DOFS_PER_NODE * nodes + W], axis=1)
    rows = np.repeat(dofs, 2, axis=1).ravel()
    cols = np.tile(dofs, (1, 2)).ravel()
    return sp.csr_matrix((blocks.ravel(), (rows, cols)), shape=(model.n_dofs, model.n_dofs))


def static_equilibrium(model: FiniteElementModel, tolerance: float = 1e-8,
                       max_iterations: int = 100) -> StaticState:
    """Static state Q0 of the pipe resting on the borehole wall under its weight.

    Parameters
    ----------
    model : FiniteElementModel
    tolerance : float
        Convergence when ‖residual‖ < tolerance × ‖F_g‖ and the last correction is below
        tolerance × gap.
    max_iterations : int

    Returns
    -------
    StaticState

    Raises
    ------
    StaticSolveError
        If Newton's method does not converge.
    """
    p = model.parameters
    constants = wall_constants(p)
    free = model.free_dofs
    q = np.zeros(model.n_dofs)
    if p.gravity == 0.0:
        return StaticState(q, np.zeros(model.n_nodes), 0, 0.0)
    q[W::DOFS_PER_NODE][1:-1] = -p.gap
    scale = np.linalg.norm(model.gravity_load)
    residual, normal = _residual(model, q, constants)
    norm = np.linalg.norm(residual[free])
    for iteration in range(1, max_iterations + 1):
        tangent = (model.stiffness + _wall_tangent(model, q))[free][:, free].tocsc()
        step = np.zeros_like(q)
        step[free] = -spla.spsolve(tangent, residual[free])
        length = 1.0
        while True:
            trial = q + length * step
            trial_residual, trial_normal = _residual(model, trial, constants)
            trial_norm = np.linalg.norm(trial_residual[free])
            if trial_norm < norm or length < 1e-6:
                break
            length *= 0.5
        q, residual, normal, norm = trial, trial_residual, trial_normal, trial_norm
        if norm < tolerance * scale and np.max(np.abs(length * step)) < tolerance * p.gap:
            return StaticState(q, normal, iteration, norm / scale)
    raise StaticSolveError(f"static equilibrium: no convergence in {max_iterations} Newton "
                           f"iterations (relative residual {norm / scale:.2e})")
