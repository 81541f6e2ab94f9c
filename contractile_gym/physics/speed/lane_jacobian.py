"""The contact part of the step matrix's Jacobian for LANES soft disks at once, in lanes.

:func:`jacobian.contact_jacobian` of every lane of a block (lanes.py, solver/block.py),
where the disk is near the support (dmin <= rho: the analytic slopes of the moments).
Each lane gets the scalar function's bits (``tests/physics/test_lane_jacobian.py``):

* the circle integrals of the slopes (:func:`boundary_integrals.circle_moments3`, one
  per field exponent) run the Legendre recurrence with the lanes innermost, as lanes.py
  does for the moments themselves;
* the chain rule (:func:`jacobian.jacobian_columns`) runs in one loop over the lanes,
  inlined; a field that is off in a lane gets zero slopes by a select.

A lane far from the support (its slopes by forward differences) is left to the scalar
function: J_NEAR says which lanes the results here are for.  The contact part goes into
the step rows S_JC, from which step_phases.assemble_jacobian sums the step's Jacobian.
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.boundary_integrals import circle3_from
from contractile_gym.physics.model.contact import (
    field_on,
    friction_shares_damping,
    support_frame,
)
from contractile_gym.physics.model.dynamics import body_matrices
from contractile_gym.physics.solver.block import R_P, S_JC, S_MOM, S_Y0, at, moments_from_rows
from contractile_gym.physics.solver.jacobian import (
    NO_SLOPES,
    field_slopes_from,
    jacobian_columns,
    nearest_direction,
    slopes_of_fields,
)
from contractile_gym.physics.speed.lanes import (
    LANES,
    N_ROWS,
    WIDTH,
    legendre_rows,
    load_four,
    load_params,
    state_at,
    store_four,
)

NDOF = layout.NQ  # a soft body's generalized coordinates

# --- rows after the right-hand side's scratch (lanes.py) ---------------------------------
J_MATS = N_ROWS  # R, U, P, dP/dt of y (16 rows)
J_GEO = J_MATS + 16  # rho and the nearest direction e (3 rows)
J_LEG = J_GEO + 3  # the Legendre recurrence (lanes.legendre_rows: 11 rows)
J_C3 = J_LEG + 11  # (J, U1, U2, U3) of the slopes of repulsion, adhesion, damping, friction
J_C3_NEW = J_C3 + 16  # circle_moments3 as _circle3 computes it (4 rows)
J_OK = J_C3_NEW + 4  # out: 1.0 where the contact part's wrenches are finite
J_NEAR = J_OK + 1  # out: 1.0 where the disk is near the support (the results hold there)
N_BLOCK_ROWS = J_NEAR + 1


@njit(cache=True, error_model="numpy")
def _frame(block):
    """y's matrices, rho and nearest direction (contact_jacobian's start) into the rows."""
    for lane in range(LANES):
        y = state_at(block, S_Y0, lane)
        prm = load_params(block, lane)
        r, u, pm, pd = body_matrices(y, False)
        store_four(block, J_MATS, lane, r)
        store_four(block, J_MATS + 4, lane, u)
        store_four(block, J_MATS + 8, lane, pm)
        store_four(block, J_MATS + 12, lane, pd)
        n, tau, dc, a = support_frame(prm, (y[layout.Q_X], y[layout.Q_Y]), pm)
        rho = prm[layout.P_RADIUS] * math.sqrt(a[0] * a[0] + a[1] * a[1])
        e = nearest_direction(a)
        block[at(WIDTH, J_GEO, lane)] = rho
        block[at(WIDTH, J_GEO + 1, lane)] = e[0]
        block[at(WIDTH, J_GEO + 2, lane)] = e[1]
        block[at(WIDTH, J_NEAR, lane)] = 1.0 if block[at(WIDTH, S_MOM, lane)] <= rho else 0.0


@njit(cache=True, error_model="numpy")
def _circle3(block, k):
    """circle_moments3(dmin, rho, k) of every lane into the J_C3_NEW rows."""
    legendre_rows(block, J_LEG, S_MOM, J_GEO, k, True)
    lanes = min(LANES, block.shape[0])  # (see lanes.legendre_rows)
    for lane in range(lanes):
        store_four(block, J_C3_NEW, lane, circle3_from(
            block[at(WIDTH, S_MOM, lane)], block[at(WIDTH, J_GEO, lane)], k,
            block[at(WIDTH, J_LEG + 7, lane)], block[at(WIDTH, J_LEG + 8, lane)],
            block[at(WIDTH, J_LEG + 9, lane)], block[at(WIDTH, J_LEG + 10, lane)]))


@njit(cache=True, error_model="numpy", inline="always")
def _field_slopes(block, lane, on, k, row, rad, e):
    j, u1, u2, u3 = load_four(block, row, lane)
    return field_slopes_from(rad, e, k, j, u1, u2, u3) if on else NO_SLOPES


@njit(cache=True, error_model="numpy", inline="always")
def _put_column(block, lane, col, c):
    o = S_JC + col
    block[at(WIDTH, o, lane)] = c[0]
    block[at(WIDTH, o + 2 * NDOF, lane)] = c[1]
    block[at(WIDTH, o + 4 * NDOF, lane)] = c[2]
    block[at(WIDTH, o + 6 * NDOF, lane)] = c[3]
    block[at(WIDTH, o + 8 * NDOF, lane)] = c[4]


@njit(cache=True, error_model="numpy")
def _columns(block, k_rep, k_adh, k_damp, k_fric):
    """jacobian_columns of every lane from the slopes' circle integrals into S_JC."""
    for lane in range(LANES):
        y = state_at(block, S_Y0, lane)
        prm = load_params(block, lane)
        rad = prm[layout.P_RADIUS]
        e = (block[at(WIDTH, J_GEO + 1, lane)], block[at(WIDTH, J_GEO + 2, lane)])
        rep = _field_slopes(block, lane, True, k_rep, J_C3, rad, e)
        adh = _field_slopes(block, lane, field_on(prm[layout.P_BETA_A]), k_adh, J_C3 + 4, rad, e)
        damp = _field_slopes(block, lane, field_on(prm[layout.P_BETA_D]), k_damp, J_C3 + 8,
                             rad, e)
        fric = _field_slopes(block, lane, field_on(prm[layout.P_BETA_F]), k_fric, J_C3 + 12,
                             rad, e)
        n = (prm[layout.P_NX], prm[layout.P_NY])
        ok, cols = jacobian_columns(y, prm, False, moments_from_rows(WIDTH, block, S_MOM, lane),
                                    slopes_of_fields(rep, adh, damp, fric),
                                    load_four(block, J_MATS, lane),
                                    load_four(block, J_MATS + 4, lane),
                                    load_four(block, J_MATS + 12, lane), n)
        _put_column(block, lane, 0, cols[0])
        _put_column(block, lane, 1, cols[1])
        _put_column(block, lane, 2, cols[2])
        _put_column(block, lane, 3, cols[3])
        _put_column(block, lane, 4, cols[4])
        _put_column(block, lane, 5, cols[5])
        _put_column(block, lane, 6, cols[6])
        _put_column(block, lane, 7, cols[7])
        _put_column(block, lane, 8, cols[8])
        _put_column(block, lane, 9, cols[9])
        block[at(WIDTH, J_OK, lane)] = 1.0 if ok else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _circle3_into(block, k, out):
    _circle3(block, k)
    for i in range(4):
        for lane in range(LANES):
            block[at(WIDTH, out + i, lane)] = block[at(WIDTH, J_C3_NEW + i, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def _any_on(block, coefficient):
    for lane in range(LANES):
        if field_on(block[at(WIDTH, R_P + coefficient, lane)]):
            return True
    return False


@njit(cache=True, error_model="numpy")
def contact_jacobian_lanes(block, iprm):
    """:func:`jacobian.contact_jacobian` (ndof 5) of every lane at its y (S_Y0, with its
    moments in S_MOM) into S_JC; J_OK 1.0 where it is finite.  Holds where J_NEAR is
    1.0: the lanes are soft disks sharing ``iprm``."""
    k_rep = iprm[layout.I_NU_R]
    k_adh = iprm[layout.I_NU_A]
    k_damp = iprm[layout.I_NU_D]
    k_fric = iprm[layout.I_NU_F]
    _frame(block)
    _circle3_into(block, k_rep + 1, J_C3)
    if _any_on(block, layout.P_BETA_A):
        _circle3_into(block, k_adh + 1, J_C3 + 4)
    # friction with damping's exponent: the same integrals (contact_jacobian shares them)
    shared = friction_shares_damping(k_fric, k_damp)
    fric_on = _any_on(block, layout.P_BETA_F)
    if _any_on(block, layout.P_BETA_D) or (shared and fric_on):
        _circle3_into(block, k_damp + 1, J_C3 + 8)
    if fric_on and not shared:
        _circle3_into(block, k_fric + 1, J_C3 + 12)
    elif fric_on:
        for i in range(4):
            for lane in range(LANES):
                block[at(WIDTH, J_C3 + 12 + i, lane)] = block[at(WIDTH, J_C3 + 8 + i, lane)]
    _columns(block, k_rep, k_adh, k_damp, k_fric)
