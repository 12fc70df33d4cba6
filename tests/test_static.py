"""Static equilibrium of the paper's pipe lying in the borehole under its weight."""

import numpy as np
import pytest

from drillsim.config import ModelParameters
from drillsim.fe.assembly import build_finite_element_model
from drillsim.fe.element import V, W, internal_force
from drillsim.mechanics.contact import wall_constants, wall_forces
from drillsim.model.static import static_equilibrium


@pytest.fixture(scope="module")
def equilibrium():
    p = ModelParameters()
    fe = build_finite_element_model(p)
    return p, fe, static_equilibrium(fe)


def balance(fe, q):
    """f_int − F_g − F_wall at every DOF: zero on free DOFs, the reactions on fixed ones."""
    f_int = np.empty_like(q)
    internal_force(q, fe.element_length, fe.section.as_array(), f_int)
    wall = np.zeros_like(q)
    wall_forces(q, np.zeros_like(q), wall_constants(fe.parameters), wall, np.zeros(fe.n_nodes))
    return f_int - fe.gravity_load - wall, wall


def test_vertical_equilibrium_and_wall_share(equilibrium, record_property):
    p, fe, state = equilibrium
    residual, wall = balance(fe, state.displacement)
    weight = p.density * p.area * p.gravity * p.length  # N
    wall_lift = wall[W::6].sum()  # upward force of the wall on the pipe, N
    reactions = residual[fe.dof(0, W)] + residual[fe.dof(-1, W)]  # supports at x = 0, L
    assert wall_lift + reactions == pytest.approx(weight, rel=1e-3)
    share = wall_lift / weight
    record_property("wall_share_of_weight", float(share))
    assert share > 0.8, f"the wall carries only {share:.1%} of the weight"
    # The free DOFs are in equilibrium (the solver's own criterion, checked independently).
    assert np.abs(residual[fe.free_dofs]).max() < 1e-6 * weight


def test_pipe_rests_on_the_wall_except_near_the_ends(equilibrium):
    p, fe, state = equilibrium
    q = state.displacement
    v, w = q[V::6], q[W::6]
    indentation = np.hypot(v, w) - p.gap
    middle = (fe.x > 10.0) & (fe.x < 90.0)
    assert np.all(indentation[middle] >= 0.0)
    assert np.all(state.contact_force[middle] < 0.0)
    ends = (fe.x < 2.0) | (fe.x > p.length - 2.0)
    assert np.all(state.contact_force[ends] == 0.0)
    assert np.all(indentation[ends] < 0.0)
    # The pipe sinks (gravity along −z) and does not move sideways.
    assert np.abs(v).max() < 1e-12
    assert w[middle].max() < 0.0
    # Indentation is tiny: k1 = 1e10 N/m against ~190 N of nodal weight.
    assert indentation.max() < 1e-6


def test_straight_part_on_the_wall_carries_its_own_weight(equilibrium):
    # Away from the lift-off zones the pipe lies straight on the wall: each node's contact
    # force balances its own weight ρ A g h.
    p, fe, state = equilibrium
    nodal_weight = p.density * p.area * p.gravity * fe.element_length
    centre = np.abs(fe.x - p.length / 2) < 20.0
    np.testing.assert_allclose(-state.contact_force[centre], nodal_weight, rtol=1e-3)


def test_converged_and_zero_gravity_is_the_straight_pipe(equilibrium):
    _, _, state = equilibrium
    assert state.residual < 1e-8
    assert 0 < state.iterations <= 100
    fe = build_finite_element_model(ModelParameters.from_dict({"gravity": 0.0, "n_elements": 20}))
    straight = static_equilibrium(fe)
    np.testing.assert_array_equal(straight.displacement, 0.0)
    np.testing.assert_array_equal(straight.contact_force, 0.0)


@pytest.mark.parametrize("n_elements", [40, 125, 250, 1000])
def test_static_solve_converges_quickly_on_every_mesh(n_elements):
    # Started from the lying-pipe shape, Newton only refines: the lift-off points are those
    # of the Euler–Bernoulli pipe on a rigid floor, (72 EI gap/q)^¼ from the clamped drive
    # and (24 EI gap/q)^¼ from the pinned bit, to within two elements.
    fe = build_finite_element_model(ModelParameters.from_dict({"n_elements": n_elements}))
    state = static_equilibrium(fe)
    assert state.iterations <= 15
    p = fe.parameters
    load = p.density * p.area * p.gravity / fe.section.ei
    on_wall = fe.x[state.contact_force < 0]
    h = p.element_length
    assert on_wall[0] == pytest.approx((72 * p.gap / load) ** 0.25, abs=2 * h)
    assert p.length - on_wall[-1] == pytest.approx((24 * p.gap / load) ** 0.25, abs=2 * h)
