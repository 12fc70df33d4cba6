"""The step controller: where a step ends and how long the next one is.

``step_control: adaptive`` (default): the local error e of the Newmark displacement
(:func:`drillsim.dynamics.step.local_error`, relative to its tolerance) sets the next step,
Δt (0.9/e)^(1/3) within [0.2, 2] × Δt and [min_time_step, max_time_step], on the ladder
max_time_step × 2^(−k/4) so that the iteration matrix is refactorised only when the step
moves by a rung, and kept while the proposal is within [1, 1.25] × Δt. A step rejected
for its local error is retried at Δt (0.9/e)^(1/3) (at least 0.1 Δt), one rejected for
the iteration or for energy at Δt/4. ``fixed``: Δt = ``time_step``, halved where a step
fails (at most ``max_halvings`` times), back to Δt at the next grid point. Steps end on
the output grid and on the start of the analysis window.
"""

from __future__ import annotations

import numba
import numpy as np

from drillsim.dynamics.records import LOCAL_ERROR


@numba.njit(cache=True)
def on_ladder(dt, max_time_step):
    """The largest step max_time_step × 2^(−k/4) (k = 0, 1, …) not above dt."""
    if dt >= max_time_step:
        return max_time_step
    rung = np.ceil(-4.0 * np.log2(dt / max_time_step) - 1e-9)
    return max_time_step * 2.0 ** (-rung / 4.0)


@numba.njit(cache=True)
def landing(control, t, dt, next_out_time, eps_time):
    """(step, target): the next step from t, shortened to land on the next output time,
    the window's start or (fixed steps) the grid of ``time_step``; a remainder below 5 %
    of the step is taken with it."""
    target = min(next_out_time, control.t_final)
    if t < control.t_start - eps_time:
        target = min(target, control.t_start)
    if not control.adaptive:
        grid = (np.floor(t / control.time_step + 1e-6) + 1.0) * control.time_step
        target = min(target, grid)
    step = min(dt, target - t)
    if target - t - step < 0.05 * step:
        step = target - t
    return step, target


@numba.njit(cache=True)
def retry_size(control, step, reason, err):
    """The step after a rejected one (adaptive): from the local error, or a quarter."""
    factor = 0.25 if reason != LOCAL_ERROR else max(0.1, 0.9 * err ** (-1.0 / 3.0))
    return on_ladder(step * factor, control.max_time_step)


@numba.njit(cache=True)
def next_size(control, step, dt, err):
    """The step after an accepted one (adaptive).

    Δt_new = Δt (0.9/e)^(1/3), at most twice the step proposed before (a step cut short
    to land on the output grid does not shrink the next one) and at least a fifth of the
    step taken; Δt (and its factorised iteration matrix) is kept while the proposal is
    within [1, 1.25] × Δt.
    """
    raw = 2.0 * dt if err <= 0.0 else step * 0.9 * err ** (-1.0 / 3.0)
    proposal = min(max(raw, 0.2 * step), 2.0 * dt)
    if dt <= proposal <= 1.25 * dt:
        proposal = dt
    return on_ladder(
        min(max(proposal, control.min_time_step), control.max_time_step),
        control.max_time_step,
    )
