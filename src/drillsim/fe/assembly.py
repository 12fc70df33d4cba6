"""Mesh, sparse assembly of [M], [K], [C] = c[M], the gravity load, boundary conditions.

Global DOF ``6 i + k`` is field ``k`` (u, v, w, θx, θy, θz) of node ``i``; node 0 is the
drive end (x = 0), node N the bit (x = L). Boundary conditions (paper §2.1, model.md §1):

- x = 0: v = w = 0 and θy = θz = 0; u(0, t) = V0 t and θx(0, t) = Ω t are imposed, so in
  the lifted problem (model.md §1) all six DOFs of node 0 are homogeneous constraints;
- x = L: v = w = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from drillsim.config import ModelParameters
from drillsim.fe.element import (
    DOFS_PER_NODE,
    THETA_X,
    THETA_Y,
    THETA_Z,
    Section,
    U,
    V,
    W,
    element_mass,
    element_stiffness,
)


@dataclass(frozen=True)
class FiniteElementModel:
    """The assembled linear model of the drillstring.

    Attributes
    ----------
    parameters : ModelParameters
    section : Section
    x : ndarray, shape (n_nodes,)
        Node positions, m.
    mass, stiffness, damping : scipy.sparse.csr_matrix, shape (n_dofs, n_dofs)
        [M] (kg), [K] (N/m), [C] = c [M] (N s/m).
    gravity_load : ndarray, shape (n_dofs,)
        Consistent nodal load of the weight, along −z (N).
    fixed_dofs : ndarray of int
        DOFs held at zero in the lifted problem.
    free_dofs : ndarray of int
        The complement of ``fixed_dofs``.
    """

    parameters: ModelParameters
    section: Section
    x: np.ndarray
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    damping: sp.csr_matrix
    gravity_load: np.ndarray
    fixed_dofs: np.ndarray
    free_dofs: np.ndarray

    @property
    def n_nodes(self) -> int:
        return self.x.size

    @property
    def n_dofs(self) -> int:
        return DOFS_PER_NODE * self.x.size

    @property
    def element_length(self) -> float:
        return float(self.x[1] - self.x[0])

    def dof(self, node: int, field_index: int) -> int:
        """Global index of ``field_index`` (0–5) at ``node`` (negative counts from the bit)."""
        return DOFS_PER_NODE * (node % self.n_nodes) + field_index

    def field(self, q: np.ndarray, field_index: int) -> np.ndarray:
        """View of one field at every node, from a global vector (or stack of them)."""
        return q[..., field_index::DOFS_PER_NODE]

    def rigid_translation(self) -> np.ndarray:
        """Unit rigid axial translation e_u (u = 1 at every node)."""
        e = np.zeros(self.n_dofs)
        e[U::DOFS_PER_NODE] = 1.0
        return e

    def rigid_spin(self) -> np.ndarray:
        """Unit rigid spin about x, e_θ (θx = 1 at every node)."""
        e = np.zeros(self.n_dofs)
        e[THETA_X::DOFS_PER_NODE] = 1.0
        return e


def boundary_dofs(n_nodes: int) -> np.ndarray:
    """Constrained DOFs of the lifted problem: all of node 0, v and w at the bit."""
    last = DOFS_PER_NODE * (n_nodes - 1)
    return np.array([U, V, W, THETA_X, THETA_Y, THETA_Z, last + V, last + W])


def assemble_matrix(element_matrix: np.ndarray, n_elements: int) -> sp.csr_matrix:
    """Assemble identical 12 × 12 element matrices along a uniform mesh (sparse CSR)."""
    starts = DOFS_PER_NODE * np.arange(n_elements)
    local = np.arange(12)
    dofs = starts[:, None] + local[None, :]  # (n_el, 12)
    rows = np.repeat(dofs, 12, axis=1).ravel()
    cols = np.tile(dofs, (1, 12)).ravel()
    values = np.tile(element_matrix.ravel(), n_elements)
    n = DOFS_PER_NODE * (n_elements + 1)
    return sp.coo_matrix((values, (rows, cols)), shape=(n, n)).tocsr()


def gravity_load(parameters: ModelParameters) -> np.ndarray:
    """Consistent nodal weight vector along −z: −ρ A g h/2 per element end (N)."""
    n_nodes = parameters.n_nodes
    per_element = (
        parameters.density * parameters.area * parameters.gravity * parameters.element_length
    )
    nodal = np.full(n_nodes, per_element)
    nodal[[0, -1]] *= 0.5
    load = np.zeros(DOFS_PER_NODE * n_nodes)
    load[W::DOFS_PER_NODE] = -nodal
    return load


def build_finite_element_model(parameters: ModelParameters) -> FiniteElementModel:
    """Mesh the pipe and assemble [M], [K], [C] and the gravity load (model.md §3).

    Parameters
    ----------
    parameters : ModelParameters

    Returns
    -------
    FiniteElementModel
    """
    section = Section.from_parameters(parameters)
    h = parameters.element_length
    n_el = parameters.n_elements
    mass = assemble_matrix(element_mass(section, h), n_el)
    stiffness = assemble_matrix(element_stiffness(section, h), n_el)
    fixed = boundary_dofs(parameters.n_nodes)
    free = np.setdiff1d(np.arange(DOFS_PER_NODE * parameters.n_nodes), fixed)
    return FiniteElementModel(
        parameters=parameters,
        section=section,
        x=np.linspace(0.0, parameters.length, parameters.n_nodes),
        mass=mass,
        stiffness=stiffness,
        damping=parameters.damping * mass + parameters.damping_stiffness * stiffness,
        gravity_load=gravity_load(parameters),
        fixed_dofs=fixed,
        free_dofs=free,
    )
