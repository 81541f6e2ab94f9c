"""The right-hand side of LANES soft disks at once, in SIMD lanes.

A *block* holds LANES bodies component-major: one float64 array in which every quantity
is a row of LANES numbers (``block[row * LANES + lane]``).  The kernels loop over the
lanes innermost, and each loop body is the scalar code of :mod:`dynamics` inlined
(arithmetic only), so LLVM's loop vectorizer runs it on 4 lanes per instruction (AVX2
``ymm``; 512-bit ``zmm`` code, forced, ran slower: docs/speed_history.md).
The operations of a lane are those of :func:`dynamics.evaluate` in the same order, so the
results are bit for bit the same (``tests/physics/test_lanes.py``).

What the vectorizer needs, and why the code looks as it does:

* one array for everything: rows at constant offsets, so it can prove that no store of
  one row overwrites a load of another (separate arrays would need run-time checks);
* no calls that stay calls and no inner loops in a lane loop: the Legendre recurrence of
  the disk moments runs with the lanes innermost (its length is the exponent, the same
  for every lane of a block), and what has loops or library calls (a prescribed G(t),
  the trapezoidal rule of a disk far from the support) runs lane by lane;
* the drive mode a compile-time constant of each loop (one kernel per mode), so the loop
  body has no branch on it;
* tuple results stored element by element (a tuple indexed by a loop variable is a
  ``switch``, which stops the vectorizer).

Bodies of a block share their integer parameters (``iprm``: shape, exponents, drive
kind); the float parameters and the drive are per lane.  Soft disks only
(``lane_stepper.lanes_fit``): polygons and rigid bodies take the scalar kernels.
"""

from __future__ import annotations

from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.boundary_integrals import (
    CIRCLE_TRAP_RATIO,
    LEGENDRE_START,
    TWO_PI,
    circle_from_legendre,
    circle_u_trap,
    legendre_advance,
    legendre_start,
)
from contractile_gym.physics.model.contact import (
    adhesion_potential,
    disk_geometry,
    disk_moments_from,
    field_on,
    friction_shares_damping,
    repulsion_potential,
    support_frame,
)
from contractile_gym.physics.model.drives import (
    MODE_COUPLE,
    MODE_FROZEN,
    MODE_PRESCRIBED,
    drive_mode,
    prescribed_contraction,
)
from contractile_gym.physics.model.dynamics import body_matrices, rhs_terms
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.model.observation import energy_from
from contractile_gym.physics.solver.block import (
    N_STEP_ROWS,
    R_D,
    R_MOM,
    R_P,
    R_T,
    R_Y,
    R_YDOT,
    at,
    token,
)

LANES = 8  # 2 vectors of 4 a loop: about as fast as 4 or 16 lanes (docs/speed_history.md)
WIDTH = token(LANES)  # the lanes' width as a type, for solver/step_phases.py

# --- rows of a block: the right-hand side's and the step's (solver/block.py), then these
R_GEO = N_STEP_ROWS  # scratch: the disk's rho, ex, ey
R_LEG = R_GEO + 3  # scratch: the Legendre recurrence (legendre_rows: 11 rows), then s^-k
R_FIELD = R_LEG + 12  # scratch: the moments of one exponent (6 rows)
R_DRIVE = R_FIELD + 6  # a prescribed G and X (8 rows), kept for their R_DRIVE_KEY
R_MATS = R_DRIVE + 8  # scratch: R, U, P, dP/dt of the state (16 rows; sin and cos once)
R_E = R_MATS + 16  # out (stored_energy_lanes): K + U + Phi + W of the state
R_DRIVE_KEY = R_E + 1  # the time and drive parameters R_DRIVE holds G and X of (1 + ND rows)
N_ROWS = R_DRIVE_KEY + 1 + layout.ND
M_REP = R_MOM + 1
M_ADH = M_REP + 6
M_DAMP = M_ADH + 6
M_FRIC = M_DAMP + 6


@njit(cache=True, error_model="numpy", inline="always")
def _state(block, lane):
    return state_at(block, R_Y, lane)


@njit(cache=True, error_model="numpy", inline="always")
def state_at(block, row, lane):
    """The NY-tuple of a lane's state held in the NY rows from ``row``."""
    o = row * LANES + lane
    return (block[o], block[o + LANES], block[o + 2 * LANES], block[o + 3 * LANES],
            block[o + 4 * LANES], block[o + 5 * LANES], block[o + 6 * LANES],
            block[o + 7 * LANES], block[o + 8 * LANES], block[o + 9 * LANES],
            block[o + 10 * LANES], block[o + 11 * LANES], block[o + 12 * LANES],
            block[o + 13 * LANES], block[o + 14 * LANES])


@njit(cache=True, error_model="numpy", inline="always")
def load_params(block, lane):
    o = R_P * LANES + lane
    return (block[o], block[o + LANES], block[o + 2 * LANES], block[o + 3 * LANES],
            block[o + 4 * LANES], block[o + 5 * LANES], block[o + 6 * LANES],
            block[o + 7 * LANES], block[o + 8 * LANES], block[o + 9 * LANES],
            block[o + 10 * LANES], block[o + 11 * LANES], block[o + 12 * LANES],
            block[o + 13 * LANES], block[o + 14 * LANES], block[o + 15 * LANES],
            block[o + 16 * LANES], block[o + 17 * LANES], block[o + 18 * LANES],
            block[o + 19 * LANES], block[o + 20 * LANES], block[o + 21 * LANES],
            block[o + 22 * LANES])


@njit(cache=True, error_model="numpy", inline="always")
def _drive(block, lane):
    o = R_D * LANES + lane
    return (block[o], block[o + LANES], block[o + 2 * LANES], block[o + 3 * LANES],
            block[o + 4 * LANES], block[o + 5 * LANES], block[o + 6 * LANES],
            block[o + 7 * LANES], block[o + 8 * LANES])


@njit(cache=True, error_model="numpy", inline="always")
def load_six(block, row, lane):
    o = row * LANES + lane
    return (block[o], block[o + LANES], block[o + 2 * LANES], block[o + 3 * LANES],
            block[o + 4 * LANES], block[o + 5 * LANES])


@njit(cache=True, error_model="numpy", inline="always")
def _put_six(block, row, lane, m):
    o = row * LANES + lane
    block[o] = m[0]
    block[o + LANES] = m[1]
    block[o + 2 * LANES] = m[2]
    block[o + 3 * LANES] = m[3]
    block[o + 4 * LANES] = m[4]
    block[o + 5 * LANES] = m[5]


@njit(cache=True, error_model="numpy", inline="always")
def store_four(block, row, lane, m):
    o = row * LANES + lane
    block[o] = m[0]
    block[o + LANES] = m[1]
    block[o + 2 * LANES] = m[2]
    block[o + 3 * LANES] = m[3]


@njit(cache=True, error_model="numpy", inline="always")
def load_four(block, row, lane):
    o = row * LANES + lane
    return (block[o], block[o + LANES], block[o + 2 * LANES], block[o + 3 * LANES])


@njit(cache=True, error_model="numpy")
def _geometry(block):
    """dmin (into the moments' first row) and the disk's rho and nearest direction."""
    for lane in range(LANES):
        y = _state(block, lane)
        prm = load_params(block, lane)
        r, u, pm, pd = body_matrices(y, False)
        store_four(block, R_MATS, lane, r)
        store_four(block, R_MATS + 4, lane, u)
        store_four(block, R_MATS + 8, lane, pm)
        store_four(block, R_MATS + 12, lane, pd)
        n, tau, dc, a = support_frame(prm, (y[layout.Q_X], y[layout.Q_Y]), pm)
        # a disk's min_distance is _disk_geometry's dmin (the same operations)
        dmin, rho, ex, ey = disk_geometry(prm, dc, a[0], a[1])
        # a soft body with chi <= 0 is inadmissible (dynamics.INADMISSIBLE)
        block[R_MOM * LANES + lane] = dmin if y[layout.Q_CH] > 0.0 else -1.0
        block[R_GEO * LANES + lane] = rho
        block[(R_GEO + 1) * LANES + lane] = ex
        block[(R_GEO + 2) * LANES + lane] = ey


@njit(cache=True, error_model="numpy", inline="always")
def legendre_rows(block, row, dmin_row, rho_row, steps, with_j):
    """boundary_integrals.legendre_run of every lane, the lanes innermost, into the 11 rows
    from ``row``: s, x, 1/s, then the recurrence's state: s^-m, P_m, P_{m-1}, and, as each
    caller needs (``with_j`` a constant of it), P_{m-2} (the moments) or J_m .. J_{m-3}
    (the slopes)."""
    # a lane count the compiler does not know: it then vectorizes these short loops
    # instead of unrolling them into scalar code
    lanes = min(LANES, block.shape[0])
    for lane in range(lanes):
        s, x, inv_s = legendre_start(block[at(WIDTH, dmin_row, lane)],
                                     block[at(WIDTH, rho_row, lane)])
        block[at(WIDTH, row, lane)] = s
        block[at(WIDTH, row + 1, lane)] = x
        block[at(WIDTH, row + 2, lane)] = inv_s
        start = LEGENDRE_START
        block[at(WIDTH, row + 3, lane)] = start[0]
        block[at(WIDTH, row + 4, lane)] = start[1]
        block[at(WIDTH, row + 5, lane)] = start[2]
        block[at(WIDTH, row + 6, lane)] = start[3]
        block[at(WIDTH, row + 7, lane)] = start[4]
        block[at(WIDTH, row + 8, lane)] = start[5]
        block[at(WIDTH, row + 9, lane)] = start[6]
        block[at(WIDTH, row + 10, lane)] = start[7]
    o = row + 3
    for m in range(1, steps + 1):
        for lane in range(lanes):
            rec = (block[at(WIDTH, o, lane)], block[at(WIDTH, o + 1, lane)],
                   block[at(WIDTH, o + 2, lane)],
                   0.0 if with_j else block[at(WIDTH, o + 3, lane)],
                   block[at(WIDTH, o + 4, lane)] if with_j else 0.0,
                   block[at(WIDTH, o + 5, lane)] if with_j else 0.0,
                   block[at(WIDTH, o + 6, lane)] if with_j else 0.0,
                   block[at(WIDTH, o + 7, lane)] if with_j else 0.0)
            rec = legendre_advance(m, block[at(WIDTH, row + 1, lane)],
                                   block[at(WIDTH, row + 2, lane)], rec)
            block[at(WIDTH, o, lane)] = rec[0]
            block[at(WIDTH, o + 1, lane)] = rec[1]
            block[at(WIDTH, o + 2, lane)] = rec[2]
            if not with_j:
                block[at(WIDTH, o + 3, lane)] = rec[3]
            else:
                block[at(WIDTH, o + 4, lane)] = rec[4]
                block[at(WIDTH, o + 5, lane)] = rec[5]
                block[at(WIDTH, o + 6, lane)] = rec[6]
                block[at(WIDTH, o + 7, lane)] = rec[7]


@njit(cache=True, error_model="numpy")
def _field(block, k):
    """Disk moments of d^-k of every lane into the R_FIELD rows: circle_moments and
    contact._disk_moments with the lanes innermost (the same functions, in order)."""
    leg = R_LEG * LANES
    legendre_rows(block, R_LEG, R_MOM, R_GEO, k - 1, False)
    lanes = min(LANES, block.shape[0])  # (see legendre_rows)
    for lane in range(lanes):
        # s^-k, as circle_moments takes it
        block[leg + 11 * LANES + lane] = block[leg + 3 * LANES + lane] * block[
            leg + 2 * LANES + lane]
    for lane in range(lanes):
        j_k, u1, u2 = circle_from_legendre(
            block[R_MOM * LANES + lane], block[R_GEO * LANES + lane], block[leg + lane], k,
            block[leg + 4 * LANES + lane], block[leg + 5 * LANES + lane],
            block[leg + 6 * LANES + lane], block[leg + 11 * LANES + lane])
        _put_six(block, R_FIELD, lane, disk_moments_from(
            block[(R_P + layout.P_RADIUS) * LANES + lane], j_k, u1, u2,
            block[(R_GEO + 1) * LANES + lane], block[(R_GEO + 2) * LANES + lane]))
    # far from the support circle_moments takes the trapezoidal rule: lane by lane
    for lane in range(LANES):
        dmin = block[R_MOM * LANES + lane]
        rho = block[R_GEO * LANES + lane]
        if dmin > CIRCLE_TRAP_RATIO * rho:
            j_k = TWO_PI * block[leg + 4 * LANES + lane] * block[leg + 11 * LANES + lane]
            u1, u2 = circle_u_trap(dmin, rho, k)
            _put_six(block, R_FIELD, lane, disk_moments_from(
                block[(R_P + layout.P_RADIUS) * LANES + lane], j_k, u1, u2,
                block[(R_GEO + 1) * LANES + lane], block[(R_GEO + 2) * LANES + lane]))


@njit(cache=True, error_model="numpy", inline="always")
def _keep_field(block, row, beta_row):
    """The R_FIELD moments into ``row`` where the lane's field is on, else zeros."""
    for lane in range(LANES):
        on = field_on(block[beta_row * LANES + lane])
        m = load_six(block, R_FIELD, lane)
        _put_six(block, row, lane, m if on else (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))


@njit(cache=True, error_model="numpy", inline="always")
def _any_on(block, beta_row):
    """Whether the field is on in any lane (its moments are then computed for all)."""
    for lane in range(LANES):
        if field_on(block[beta_row * LANES + lane]):
            return True
    return False


@njit(cache=True, error_model="numpy")
def _moments(block, k_rep, k_adh, k_damp, k_fric):
    """contact.field_moments of every lane (zeros for absent fields), by its rule of which
    fields are computed (contact.field_on, contact.friction_shares_damping)."""
    _field(block, k_rep)
    for lane in range(LANES):
        _put_six(block, M_REP, lane, load_six(block, R_FIELD, lane))
    beta_a = R_P + layout.P_BETA_A
    beta_d = R_P + layout.P_BETA_D
    beta_f = R_P + layout.P_BETA_F
    if _any_on(block, beta_a):
        _field(block, k_adh)
    _keep_field(block, M_ADH, beta_a)
    shared = friction_shares_damping(k_fric, k_damp)
    if _any_on(block, beta_d) or (shared and _any_on(block, beta_f)):
        _field(block, k_damp)
    _keep_field(block, M_DAMP, beta_d)
    if shared:
        _keep_field(block, M_FRIC, beta_f)
        return
    if _any_on(block, beta_f):
        _field(block, k_fric)
    _keep_field(block, M_FRIC, beta_f)


@njit(cache=True, error_model="numpy", inline="always")
def _drive_known(block, lane):
    """Whether R_DRIVE holds G and X of the lane's time and drive (a step's last stage and
    its new state share their time: t + 1.0 hh = t + hh)."""
    if block[R_DRIVE_KEY * LANES + lane] != block[R_T * LANES + lane]:
        return False
    for i in range(layout.ND):
        if block[(R_DRIVE_KEY + 1 + i) * LANES + lane] != block[(R_D + i) * LANES + lane]:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _prescribed_drive(block, kind):
    """G(t) and X of a prescribed drive, lane by lane (branches and library calls), where
    R_DRIVE does not hold them already."""
    for lane in range(LANES):
        if _drive_known(block, lane):
            continue
        t = block[R_T * LANES + lane]
        g, x = prescribed_contraction(t, kind, _drive(block, lane))
        store_four(block, R_DRIVE, lane, g)
        store_four(block, R_DRIVE + 4, lane, x)
        block[R_DRIVE_KEY * LANES + lane] = t
        for i in range(layout.ND):
            block[(R_DRIVE_KEY + 1 + i) * LANES + lane] = block[(R_D + i) * LANES + lane]


@njit(cache=True, error_model="numpy", inline="always")
def _rhs_lanes(block, mode):
    for lane in range(LANES):
        y = _state(block, lane)
        prm = load_params(block, lane)
        r = load_four(block, R_MATS, lane)
        u = load_four(block, R_MATS + 4, lane)
        pm = load_four(block, R_MATS + 8, lane)
        pd = load_four(block, R_MATS + 12, lane)
        moments = (block[R_MOM * LANES + lane], load_six(block, M_REP, lane),
                   load_six(block, M_ADH, lane), load_six(block, M_DAMP, lane),
                   load_six(block, M_FRIC, lane))
        if mode == MODE_PRESCRIBED:
            g = load_four(block, R_DRIVE, lane)
            x = load_four(block, R_DRIVE + 4, lane)
        else:  # dynamics.drive_shape
            g = matrix_of(y[layout.G_TH], y[layout.G_KA], y[layout.G_CH])
            x = (0.0, 0.0, 0.0, 0.0)
        d = rhs_terms(block[R_T * LANES + lane], y, prm, False, mode, _drive(block, lane),
                      moments, r, u, pm, pd, g, x)
        o = R_YDOT * LANES + lane
        block[o] = d[0]
        block[o + LANES] = d[1]
        block[o + 2 * LANES] = d[2]
        block[o + 3 * LANES] = d[3]
        block[o + 4 * LANES] = d[4]
        block[o + 5 * LANES] = d[5]
        block[o + 6 * LANES] = d[6]
        block[o + 7 * LANES] = d[7]
        block[o + 8 * LANES] = d[8]
        block[o + 9 * LANES] = d[9]
        block[o + 10 * LANES] = d[10]
        block[o + 11 * LANES] = d[11]
        block[o + 12 * LANES] = d[12]
        block[o + 13 * LANES] = d[13]
        block[o + 14 * LANES] = d[14]


# one kernel per drive mode: the mode is then a constant inside the vectorized loop
@njit(cache=True, error_model="numpy")
def _rhs_couple(block):
    _rhs_lanes(block, MODE_COUPLE)


@njit(cache=True, error_model="numpy")
def _rhs_prescribed(block):
    _rhs_lanes(block, MODE_PRESCRIBED)


@njit(cache=True, error_model="numpy")
def _rhs_frozen(block):
    _rhs_lanes(block, MODE_FROZEN)


@njit(cache=True, error_model="numpy")
def evaluate_lanes(block, iprm):
    """:func:`dynamics.evaluate` of every lane of ``block``: dy/dt into the R_YDOT rows and
    the moments into the R_MOM rows (row R_MOM: dmin; not positive: inadmissible, and
    then the lane's other outputs are meaningless, as evaluate's are).

    The lanes are soft disks sharing ``iprm``; a lane a stepper has no body for holds any
    admissible state (its results are computed and ignored).
    """
    _geometry(block)
    _moments(block, iprm[layout.I_NU_R], iprm[layout.I_NU_A], iprm[layout.I_NU_D],
             iprm[layout.I_NU_F])
    kind = iprm[layout.I_DRIVE]
    mode = drive_mode(kind)
    if mode == MODE_PRESCRIBED:
        _prescribed_drive(block, kind)
        _rhs_prescribed(block)
    elif mode == MODE_COUPLE:
        _rhs_couple(block)
    else:
        _rhs_frozen(block)


@njit(cache=True, error_model="numpy", inline="always")
def _energy_lanes(block, prescribed):
    for lane in range(LANES):
        y = _state(block, lane)
        if prescribed:
            g = load_four(block, R_DRIVE, lane)
        else:
            g = matrix_of(y[layout.G_TH], y[layout.G_KA], y[layout.G_CH])
        block[R_E * LANES + lane] = energy_from(
            y, load_params(block, lane), False, load_four(block, R_MATS + 8, lane),
            load_four(block, R_MATS + 12, lane), g, block[R_E * LANES + lane])


@njit(cache=True, error_model="numpy")
def _energy_prescribed(block):
    _energy_lanes(block, True)


@njit(cache=True, error_model="numpy")
def _energy_shape(block):
    _energy_lanes(block, False)


@njit(cache=True, error_model="numpy")
def stored_energy_lanes(block, iprm):
    """:func:`observation.stored_energy` of every lane into the R_E row, right after
    :func:`evaluate_lanes` at the same states and times (it takes their P, dP/dt, a
    prescribed G and the disk's geometry from the block).  Meaningful where that
    evaluation found the state admissible (R_MOM > 0)."""
    kr = iprm[layout.I_NU_R]
    _field(block, kr - 1)  # contact.contact_potential: I0 of d^-(nu-1)
    for lane in range(LANES):
        block[R_E * LANES + lane] = repulsion_potential(
            block[(R_P + layout.P_ALPHA_R) * LANES + lane],
            block[(R_P + layout.P_BETA_R) * LANES + lane], kr, block[R_FIELD * LANES + lane])
    beta_a = R_P + layout.P_BETA_A
    if _any_on(block, beta_a):
        ka = iprm[layout.I_NU_A]
        _field(block, ka - 1)
        for lane in range(LANES):
            w = block[R_E * LANES + lane]
            w_adh = w - adhesion_potential(block[beta_a * LANES + lane], ka,
                                           block[R_FIELD * LANES + lane])
            block[R_E * LANES + lane] = w_adh if field_on(block[beta_a * LANES + lane]) else w
    if drive_mode(iprm[layout.I_DRIVE]) == MODE_PRESCRIBED:
        _energy_prescribed(block)
    else:
        _energy_shape(block)
