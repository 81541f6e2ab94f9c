"""The solver is one code for every kind of body (solver/bodies.py): a kind defined here, in
one file, with a state of another size, is stepped by the same stepper as the plane body.

The toy kind is four damped linear oscillators, q'' = -K q - C q' (K, C diagonal), with one
relaxed-shape coordinate that grows at a constant rate and the two energy integrals: a
state of 2 * 4 + 1 + 2 = 11 numbers where the plane body has 15.  Its exact solution is
known, so the test checks the stepper's numbers, not only that it runs.  The kind is
compiled in a child process with its own numba cache: a kind defined in a test must not
leave kernels in the package's cache.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

STIFFNESS = (1.0, 4.0, 25.0, 400.0)  # 1/s^2: periods from 6.3 s down to 0.31 s
DAMPING = (0.0, 0.5, 2.0, 40.0)  # 1/s: undamped to overdamped
Q0 = (1.0, -0.5, 0.2, 0.1)
V0 = (0.0, 1.0, -2.0, 0.0)
SHAPE_RATE = 0.3  # the relaxed-shape coordinate's constant rate
T_END = 3.0
TOL = 1e-6

TOY_KIND = textwrap.dedent('''
    import json
    import sys

    import numpy as np
    from numba.extending import overload

    from contractile_gym.physics.solver import bodies
    from contractile_gym.physics.solver.block import token
    from contractile_gym.physics.solver.integrator import CONTROLS, N_COUNTERS, SMOOTH_FORCE
    from contractile_gym.physics.speed.lane_stepper import advance_serial

    NQ, NG, NP = 4, 1, 8
    NY = 2 * NQ + NG + 2
    TOY = token(4)
    SHAPE_RATE = {shape_rate!r}

    def toy(kind):
        return bodies.is_kind(kind, TOY)

    @overload(bodies.sizes, inline="always")
    def _sizes(kind):
        if toy(kind):
            return lambda kind: (NQ, NG, NP, 1, 1)

    @overload(bodies.ndof, inline="always")
    def _ndof(kind, iprm):
        if toy(kind):
            return lambda kind, iprm: NQ

    @overload(bodies.couple_driven, inline="always")
    def _couple(kind, iprm):
        if toy(kind):
            return lambda kind, iprm: False

    @overload(bodies.rhs, inline="always")
    def _rhs(kind, t, y, prm, iprm, verts, drv, ydot):
        if toy(kind):
            def rhs(kind, t, y, prm, iprm, verts, drv, ydot):
                dissipation = 0.0
                for i in range(NQ):
                    ydot[i] = y[NQ + i]
                    ydot[NQ + i] = -prm[i] * y[i] - prm[NQ + i] * y[NQ + i]
                    dissipation += prm[NQ + i] * y[NQ + i] * y[NQ + i]
                ydot[2 * NQ] = SHAPE_RATE
                ydot[2 * NQ + NG] = dissipation
                ydot[2 * NQ + NG + 1] = 0.0
                return (1.0,)  # never near a support: always admissible
            return rhs

    @overload(bodies.inadmissible, inline="always")
    def _inadmissible(kind):
        if toy(kind):
            return lambda kind: (-1.0,)

    @overload(bodies.energy, inline="always")
    def _energy(kind, t, y, prm, iprm, verts, drv):
        if toy(kind):
            def energy(kind, t, y, prm, iprm, verts, drv):
                e = 0.0
                for i in range(NQ):
                    e += 0.5 * (y[NQ + i] * y[NQ + i] + prm[i] * y[i] * y[i])
                return e
            return energy

    @overload(bodies.tolerances, inline="always")
    def _tolerances(kind, prm, iprm, tol, atol):
        if toy(kind):
            def tolerances(kind, prm, iprm, tol, atol):
                for i in range(NY):
                    atol[i] = tol
            return tolerances

    @overload(bodies.energy_step_scale, inline="always")
    def _energy_step_scale(kind, prm, tol):
        if toy(kind):
            return lambda kind, prm, tol: 1e-3 * tol

    @overload(bodies.energy_magnitude, inline="always")
    def _energy_magnitude(kind, prm, iprm):
        if toy(kind):
            return lambda kind, prm, iprm: 1.0

    @overload(bodies.contact_weight, inline="always")
    def _contact_weight(kind, y, prm, iprm, moments, hg):
        if toy(kind):
            return lambda kind, y, prm, iprm, moments, hg: 0.0  # no contact

    @overload(bodies.contact_free, inline="always")
    def _contact_free(kind, prm, out):
        if toy(kind):
            def contact_free(kind, prm, out):
                for i in range(NP):
                    out[i] = prm[i]
            return contact_free

    @overload(bodies.smooth_jacobian, inline="always")
    def _smooth(kind, t, y, f0, prm_free, iprm, verts, drv, nd, yst, f, jac):
        if toy(kind):
            def smooth(kind, t, y, f0, prm_free, iprm, verts, drv, nd, yst, f, jac):
                for i in range(NQ):
                    for j in range(2 * NQ):
                        jac[i, j] = 0.0
                    jac[i, i] = -prm_free[i]
                    jac[i, NQ + i] = -prm_free[NQ + i]
            return smooth

    @overload(bodies.contact_jacobian, inline="always")
    def _contact(kind, y, prm, iprm, verts, moments, nd, jac):
        if toy(kind):
            def contact(kind, y, prm, iprm, verts, moments, nd, jac):
                for i in range(NQ):
                    for j in range(2 * NQ):
                        jac[i, j] = 0.0
                return True
            return contact

    @overload(bodies.moments_to_rows, inline="always")
    def _to_rows(kind, w, rows, row, lane, moments):
        if toy(kind):
            def to_rows(kind, w, rows, row, lane, moments):
                rows[row * len(w) + lane] = moments[0]
            return to_rows

    @overload(bodies.moments_from_rows, inline="always")
    def _from_rows(kind, w, rows, row, lane):
        if toy(kind):
            return lambda kind, w, rows, row, lane: (rows[row * len(w) + lane],)

    def run(control, q0, v0, stiffness, damping, t_end, tol):
        state = np.zeros((1, NY))
        state[0, :NQ] = q0
        state[0, NQ:2 * NQ] = v0
        prm = np.array([list(stiffness) + list(damping)], dtype=float)
        counters = np.zeros((1, N_COUNTERS), np.int64)
        status = np.zeros(1, np.int64)
        failed = advance_serial(
            TOY, np.zeros(1), np.full(1, t_end), state, prm, np.zeros((1, 8), np.int64),
            np.zeros((1, 1, 2)), np.zeros((1, 1)), tol, CONTROLS[control], np.full(1, 1e-3),
            status, counters, 100000, np.zeros((1, NQ, 2 * NQ)), np.full(1, SMOOTH_FORCE))
        return {{"failed": int(failed), "state": state[0].tolist(),
                "accepted": int(counters[0, 0]), "rejected": int(counters[0, 1])}}

    args = json.loads(sys.argv[1])
    print(json.dumps({{c: run(c, **args) for c in ("energy_test", "relaxation")}}))
''')


def _exact(t: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(q, v, energy dissipated) of the toy at t, from the matrix exponential of each
    oscillator's first-order system (and the dissipation by quadrature of its rate)."""
    q, v, dissipated = np.zeros(4), np.zeros(4), 0.0
    for i, (k, c) in enumerate(zip(STIFFNESS, DAMPING, strict=True)):
        a = np.array([[0.0, 1.0], [-k, -c]])
        w, vecs = np.linalg.eig(a)
        coef = np.linalg.solve(vecs, [Q0[i], V0[i]])

        def at(s, vecs=vecs, w=w, coef=coef):
            return np.real(vecs @ (coef * np.exp(w * s)))
        q[i], v[i] = at(t)
        # the energy lost is the dissipation's integral: the energy it had minus what is left
        e0 = 0.5 * (V0[i] ** 2 + k * Q0[i] ** 2)
        dissipated += e0 - 0.5 * (v[i] ** 2 + k * q[i] ** 2)
    return q, v, dissipated


pytestmark = pytest.mark.slow  # the kind compiles in a fresh cache: about 80 s


@pytest.fixture(scope="module")
def toy_run(tmp_path_factory) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path_factory.mktemp("toy_cache")),
               CONTRACTILE_GYM_COMPILE_AHEAD="0")
    args = json.dumps({"q0": Q0, "v0": V0, "stiffness": STIFFNESS, "damping": DAMPING,
                       "t_end": T_END, "tol": TOL})
    script = TOY_KIND.format(shape_rate=SHAPE_RATE)
    out = subprocess.run([sys.executable, "-c", script, args], env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("control", ["energy_test", "relaxation"])
def test_a_kind_with_another_state_size_is_stepped_to_its_exact_solution(toy_run, control):
    """The toy's 11-number state after 3 s, from the same stepper as the plane body's 15:
    coordinates and rates within 2e-5 of the exact solution at tol 1e-6 (what the plane
    body's stated global error bound allows: 10 x (atol + tol |y|) per second), the
    relaxed shape's constant rate integrated to round-off (by the energy test's steps)."""
    run = toy_run[control]
    assert run["failed"] == 0 and run["accepted"] > 20
    y = np.array(run["state"])
    assert y.shape == (11,)
    q, v, dissipated = _exact(T_END)
    bound = 10 * TOL * (1 + np.abs(np.concatenate([q, v]))) * T_END
    assert np.all(np.abs(y[:8] - np.concatenate([q, v])) <= bound), (y[:8], q, v)
    # the relaxed shape rides along explicitly at its constant rate: exact, but for
    # relaxation's last step, which lands on the call's end with the increment scaled
    shape_error = 1e-13 if control == "energy_test" else 10 * TOL
    assert y[8] == pytest.approx(SHAPE_RATE * T_END, rel=shape_error)
    assert y[9] == pytest.approx(dissipated, rel=1e-4)
    assert y[10] == 0.0  # no actuator, no work


def test_relaxation_closes_the_toys_energy_balance_too(toy_run):
    """Relaxation works through the kind's energy: E(t) + dissipated = E(0) to round-off for
    the toy as for the plane body, where the energy test leaves the method's error."""
    e0 = sum(0.5 * (v * v + k * q * q) for q, v, k in zip(Q0, V0, STIFFNESS, strict=True))

    def residual(run):
        y = np.array(run["state"])
        e = sum(0.5 * (y[4 + i] ** 2 + STIFFNESS[i] * y[i] ** 2) for i in range(4))
        return abs(e + y[9] - e0) / e0
    assert residual(toy_run["relaxation"]) < 1e-12
    assert residual(toy_run["energy_test"]) > 10 * residual(toy_run["relaxation"])
