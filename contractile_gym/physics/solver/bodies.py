"""The kinds of body the solver steps, and what it needs to know of each.

The solver (the control's rules in :mod:`integrator`, the step's phases in
:mod:`step_phases`, the stepper in speed/lane_stepper.py) is one code for every kind of
body.  What differs between kinds is the size of a body's state and the functions that
know its model: the right-hand side, the stored energy, the tolerances, the Jacobian's
parts.  A kind is a type, carried by a token argument (:func:`block.token`), so that each
compiled kernel has the kind's sizes as constants and calls the kind's own functions
directly.  Every function here takes the kind first; an overload per kind supplies it.

A body's state (a row of ``state``) is laid out the same way for every kind: its ``nq``
generalized coordinates, their ``nq`` rates, ``ng`` coordinates of its relaxed shape,
then the energy dissipated and the actuator work, ``2 nq + ng + 2`` numbers in all.  A
body may move fewer than ``nq`` coordinates (its ndof: a rigid plane body 3 of 5); the
others keep their values.  A kind's right-hand side returns its contact moments, a tuple
whose first entry is the nearest distance of the body to the support: a state is
admissible where it is positive.

Kinds today: :data:`PLANE`, the paper's plane body (model/layout.py).
"""

from __future__ import annotations

from numba import njit, types
from numba.extending import overload

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.drives import MODE_COUPLE, drive_mode
from contractile_gym.physics.model.dynamics import INADMISSIBLE, evaluate
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.solver import block, jacobian, plane_scales

PLANE = block.token(2)  # the plane body: p0 in R^2, P = R(theta) U(kappa, chi)
# (nq, ng, parameters, drive parameters, moments) of each kind, by its token's length
PLANE_SIZES = (layout.NQ, layout.G_CH + 1 - layout.G_TH, layout.NP, layout.ND, block.NM)
SIZES = {len(PLANE): PLANE_SIZES}
for _nq, _ng, _np, _nd, _nm in SIZES.values():  # the block's rows hold every kind's
    assert (2 * _nq + _ng + 2 <= block.NYB and _nq <= block.NQ and _nm <= block.NM
            and _np <= block.NPB and _nd <= block.NDB)


def is_kind(kind, token: tuple[int, ...]) -> bool:
    """Whether ``kind`` (a numba type) is the type of the kind ``token``."""
    return isinstance(kind, types.UniTuple) and kind.count == len(token)


def state_size_of(kind: tuple[int, ...]) -> int:
    """The length of a state row of the kind ``kind`` (a token), in Python."""
    nq, ng = SIZES[len(kind)][:2]
    return 2 * nq + ng + 2


# --- the kind's sizes: constants of each compiled kernel ----------------------------

def sizes(kind):  # pragma: no cover - compiled code takes the kind's overload
    """(nq, ng, parameters, drive parameters, moments) of the kind."""
    raise NotImplementedError


@overload(sizes, inline="always")
def _sizes(kind):
    if is_kind(kind, PLANE):
        return lambda kind: PLANE_SIZES  # (a global: numba freezes it as a constant)
    return None


@njit(cache=True, error_model="numpy", inline="always")
def state_size(kind):
    """The length of the kind's state row."""
    nq, ng = sizes(kind)[0], sizes(kind)[1]
    return 2 * nq + ng + 2


@njit(cache=True, error_model="numpy", inline="always")
def velocity_row(kind):
    """The first of the rates in a state row (the coordinates come first)."""
    return sizes(kind)[0]


@njit(cache=True, error_model="numpy", inline="always")
def shape_rows(kind):
    """(first, end) of the relaxed shape's coordinates in a state row."""
    nq, ng = sizes(kind)[0], sizes(kind)[1]
    return 2 * nq, 2 * nq + ng


@njit(cache=True, error_model="numpy", inline="always")
def dissipated_row(kind):
    """The row of the energy dissipated (the actuator work follows it)."""
    return shape_rows(kind)[1]


@njit(cache=True, error_model="numpy", inline="always")
def work_row(kind):
    """The row of the actuator work (the state's last)."""
    return shape_rows(kind)[1] + 1


# --- the kind's functions -------------------------------------------------------------

def ndof(kind, iprm):  # pragma: no cover - compiled code takes the kind's overload
    """The coordinates a body with integer parameters ``iprm`` moves (<= nq)."""
    raise NotImplementedError


@overload(ndof, inline="always")
def _ndof(kind, iprm):
    if is_kind(kind, PLANE):
        return lambda kind, iprm: 3 if iprm[layout.I_RIGID] == 1 else 5
    return None


def couple_driven(kind, iprm):  # pragma: no cover - compiled code takes the kind's overload
    """Whether the body's relaxed shape follows a couple (its error then counts)."""
    raise NotImplementedError


@overload(couple_driven, inline="always")
def _couple_driven(kind, iprm):
    if is_kind(kind, PLANE):
        return lambda kind, iprm: drive_mode(iprm[layout.I_DRIVE]) == MODE_COUPLE
    return None


def rhs(kind, t, y, prm, iprm, verts, drv, ydot):  # pragma: no cover - overload
    """dy/dt into ``ydot``; returns y's contact moments (moments[0]: nearest distance)."""
    raise NotImplementedError


@overload(rhs, inline="always")
def _rhs(kind, t, y, prm, iprm, verts, drv, ydot):
    if is_kind(kind, PLANE):
        def plane(kind, t, y, prm, iprm, verts, drv, ydot):
            return evaluate(t, y, prm, iprm, verts, drv, ydot)
        return plane
    return None


def inadmissible(kind):  # pragma: no cover - compiled code takes the kind's overload
    """The moments of a state the right-hand side refuses (nearest distance -1)."""
    raise NotImplementedError


@overload(inadmissible, inline="always")
def _inadmissible(kind):
    if is_kind(kind, PLANE):
        return lambda kind: INADMISSIBLE
    return None


def energy(kind, t, y, prm, iprm, verts, drv):  # pragma: no cover - overload
    """The stored energy of y (kinetic, gravity, elastic, contact; the energy test's E)."""
    raise NotImplementedError


@overload(energy, inline="always")
def _energy(kind, t, y, prm, iprm, verts, drv):
    if is_kind(kind, PLANE):
        def plane(kind, t, y, prm, iprm, verts, drv):
            return stored_energy(t, y, prm, iprm, verts, drv)
        return plane
    return None


def tolerances(kind, prm, iprm, tol, atol):  # pragma: no cover - overload
    """The absolute tolerance of every state component into ``atol``."""
    raise NotImplementedError


@overload(tolerances, inline="always")
def _tolerances(kind, prm, iprm, tol, atol):
    if is_kind(kind, PLANE):
        def plane(kind, prm, iprm, tol, atol):
            plane_scales.absolute_tolerances(prm, iprm, tol, atol)
        return plane
    return None


def energy_step_scale(kind, prm, tol):  # pragma: no cover - overload
    """c: a step of h may create at most c sqrt(h) of energy (the energy test)."""
    raise NotImplementedError


@overload(energy_step_scale, inline="always")
def _energy_step_scale(kind, prm, tol):
    if is_kind(kind, PLANE):
        return lambda kind, prm, tol: plane_scales.energy_step_tolerance(prm, tol)
    return None


def energy_magnitude(kind, prm, iprm):  # pragma: no cover - overload
    """The magnitude of the terms summed in the energy (its round-off scale)."""
    raise NotImplementedError


@overload(energy_magnitude, inline="always")
def _energy_magnitude(kind, prm, iprm):
    if is_kind(kind, PLANE):
        return lambda kind, prm, iprm: plane_scales.energy_magnitude(prm, iprm)
    return None


def contact_weight(kind, y, prm, iprm, moments, hg):  # pragma: no cover - overload
    """An upper estimate of what the contact part adds to a row of the step matrix."""
    raise NotImplementedError


@overload(contact_weight, inline="always")
def _contact_weight(kind, y, prm, iprm, moments, hg):
    if is_kind(kind, PLANE):
        def plane(kind, y, prm, iprm, moments, hg):
            return plane_scales.contact_weight(y, prm, iprm, moments, hg)
        return plane
    return None


def contact_free(kind, prm, out):  # pragma: no cover - compiled code takes the overload
    """``prm`` with every contact field off into ``out`` (for the smooth part)."""
    raise NotImplementedError


@overload(contact_free, inline="always")
def _contact_free(kind, prm, out):
    if is_kind(kind, PLANE):
        return lambda kind, prm, out: jacobian.contact_free(prm, out)
    return None


def smooth_jacobian(kind, t, y, f0, prm_free, iprm, verts, drv, nd, yst, f,
                    jac):  # pragma: no cover - compiled code takes the kind's overload
    """The contact-free part of d(accelerations)/d(q, qdot) into ``jac`` (nd, 2 nd)."""
    raise NotImplementedError


@overload(smooth_jacobian, inline="always")
def _smooth_jacobian(kind, t, y, f0, prm_free, iprm, verts, drv, nd, yst, f, jac):
    if is_kind(kind, PLANE):
        def plane(kind, t, y, f0, prm_free, iprm, verts, drv, nd, yst, f, jac):
            jacobian.smooth_jacobian(t, y, f0, prm_free, iprm, verts, drv, nd, yst, f, jac)
        return plane
    return None


def contact_jacobian(kind, y, prm, iprm, verts, moments, nd,
                     jac):  # pragma: no cover - compiled code takes the kind's overload
    """The contact part of d(accelerations)/d(q, qdot) into ``jac``; whether it is finite."""
    raise NotImplementedError


@overload(contact_jacobian, inline="always")
def _contact_jacobian(kind, y, prm, iprm, verts, moments, nd, jac):
    if is_kind(kind, PLANE):
        def plane(kind, y, prm, iprm, verts, moments, nd, jac):
            return jacobian.contact_jacobian(y, prm, iprm, verts, moments, nd, jac)
        return plane
    return None


def moments_to_rows(kind, w, rows, row, lane, moments):  # pragma: no cover - overload
    """A moments tuple into a lane's rows of a block from ``row`` (NM rows at most)."""
    raise NotImplementedError


@overload(moments_to_rows, inline="always")
def _moments_to_rows(kind, w, rows, row, lane, moments):
    if is_kind(kind, PLANE):
        def plane(kind, w, rows, row, lane, moments):
            block.moments_to_rows(w, rows, row, lane, moments)
        return plane
    return None


def moments_from_rows(kind, w, rows, row, lane):  # pragma: no cover - overload
    """The moments tuple a lane holds in a block's rows from ``row``."""
    raise NotImplementedError


@overload(moments_from_rows, inline="always")
def _moments_from_rows(kind, w, rows, row, lane):
    if is_kind(kind, PLANE):
        return lambda kind, w, rows, row, lane: block.moments_from_rows(w, rows, row, lane)
    return None
