"""Array layouts shared by the Python side and the compiled kernels: all of them.

Every body of a batch is a row of these arrays (leading batch axis):

* ``state``  (N, NY)   float64 - coordinates, rates, relaxed shape, energy integrals
* ``prm``    (N, NP)   float64 - physical parameters (per body, so they may differ)
* ``iprm``   (N, NI)   int64   - shape kind, exponents, drive kind
* ``verts``  (N, MAXV, 2)      - polygon vertices about the barycenter (reference shape)
* ``drive``  (N, ND)   float64 - parameters of the drive law (meaning set by DRIVE_KIND)
* observation rows (N, NO) float64 - energies, P, dP/dt, G, Q (``BodyBatch.observe``)

Module-level integers are compile-time constants for numba.
"""

# --- state -------------------------------------------------------------------
# generalized coordinates q = (x, y, theta, kappa, chi): p0 = (x, y), P = R(theta) U(kappa, chi)
Q_X, Q_Y, Q_TH, Q_KA, Q_CH = 0, 1, 2, 3, 4
V_X, V_Y, V_TH, V_KA, V_CH = 5, 6, 7, 8, 9  # their time derivatives
G_TH, G_KA, G_CH = 10, 11, 12  # relaxed shape G = R U in the same chart
Z_DISSIPATED = 13  # integral of the dissipation rate (J per unit depth)
Z_WORK = 14  # integral of the actuator power vol Q . dG G^-1
NY = 15
NQ = 5  # generalized coordinates of a soft body (a rigid one uses the first 3)

# --- float parameters ----------------------------------------------------------
P_RHO = 0  # reference density
P_MASS = 1  # m = rho * area
P_VOL = 2  # area of the reference shape (volume per unit depth)
P_E11, P_E12, P_E22 = 3, 4, 5  # Euler tensor int rho (x-x0)(x-x0)^T dA
P_C1 = 6  # neo-Hookean modulus c1
P_MU = 7  # viscosity mu
P_MUV = 8  # resistance to contraction mu_v
P_GX, P_GY = 9, 10  # gravity acceleration vector
P_OX, P_OY = 11, 12  # a point of the support plane
P_NX, P_NY = 13, 14  # unit normal of the support, pointing into the body's side
P_ALPHA_R = 15  # repulsion coefficient alpha_r
P_BETA_R = 16  # adhesion: repulsive coefficient beta_r (exponent nu_r)
P_BETA_A = 17  # adhesion: attractive coefficient beta_a (exponent nu_a)
P_BETA_D = 18  # impact damping coefficient beta_d
P_BETA_F = 19  # viscous friction coefficient beta_f
P_RADIUS = 20  # disk radius (disk shapes)
P_LENGTH = 21  # size scale L of the body (error scaling)
P_D0 = 22  # contact distance scale d0 (error scaling)
NP = 23

# --- integer parameters --------------------------------------------------------
I_SHAPE = 0  # SHAPE_DISK or SHAPE_POLYGON
I_NVERT = 1  # number of polygon vertices
I_RIGID = 2  # 1: rigid body (P = R), 0: soft incompressible body
I_NU_R, I_NU_A, I_NU_D, I_NU_F = 3, 4, 5, 6  # contact exponents
I_DRIVE = 7  # drive kind, see DRIVE_*
NI = 8

SHAPE_DISK = 0
SHAPE_POLYGON = 1
MAXV = 16

# --- drives ----------------------------------------------------------------------
ND = 9
# G frozen (no contraction, no actuator power).
DRIVE_PASSIVE = 0
# Couple mode: Q(t) = Qc + sin(omega t + phase) Qa with deviatoric symmetric
# Qc = [[c_a, c_b], [c_b, -c_a]], Qa likewise; G evolves by eq. (24).
DRIVE_COUPLE = 1
DR_QC_A, DR_QC_B, DR_QA_A, DR_QA_B, DR_OMEGA, DR_PHASE = 0, 1, 2, 3, 4, 5
# Contraction mode, paper's Fig. 9: G = R(a) diag(gamma, 1/gamma) R(a)^T,
# gamma = 1 + (gamma0 - 1) sin(omega t + phase), a = a0 + spin t.
DRIVE_ROTATING_CONTRACTION = 2
DR_GAMMA0, DR_G_OMEGA, DR_G_PHASE, DR_AXIS0, DR_SPIN = 0, 1, 2, 3, 4
# Contraction mode with a constant rate: G(t) = exp((t - t0) X) G0, X traceless.
DRIVE_CONTRACTION_RATE = 3
DR_X11, DR_X12, DR_X21, DR_G11, DR_G12, DR_G21, DR_G22, DR_T0 = 0, 1, 2, 3, 4, 5, 6, 7

# --- observation rows (BodyBatch.observe(), one row per body) ---------------------
# energies (J per m depth), power (W per m), nearest distance to the support (m),
# P, dP/dt, G, Q (row-major 2x2), the contact force
O_KINETIC, O_GRAVITY, O_ELASTIC, O_CONTACT = 0, 1, 2, 3
O_DISSIPATED, O_WORK, O_POWER, O_MIN_DISTANCE = 4, 5, 6, 7
O_P = 8  # 4 entries, row-major
O_PDOT = 12
O_G = 16
O_Q = 20
O_FORCE_X, O_FORCE_Y = 24, 25  # total contact force f (N per m depth)
NO = 26
# the columns by name: name -> (first column, entries); 4 entries are a row-major 2x2
OBSERVATION_COLUMNS = {
    "energy_kinetic": (O_KINETIC, 1), "energy_gravity": (O_GRAVITY, 1),
    "energy_elastic": (O_ELASTIC, 1), "energy_contact": (O_CONTACT, 1),
    "dissipated": (O_DISSIPATED, 1), "external_work": (O_WORK, 1), "power": (O_POWER, 1),
    "min_distance": (O_MIN_DISTANCE, 1), "P": (O_P, 4), "Pdot": (O_PDOT, 4), "G": (O_G, 4),
    "Q": (O_Q, 4), "contact_force": (O_FORCE_X, 2),
}

# --- status codes returned per body by the integrator ----------------------------
STATUS_OK = 0
STATUS_STEP_TOO_SMALL = 1  # step size underflow: cannot keep d > 0 / meet tolerance
STATUS_TOO_MANY_STEPS = 2
STATUS_NONFINITE = 3  # the state became non-finite (never returned as a result)
STATUS_BAD_INPUT = 4  # non-finite input state or drive

# --- environment step terms (contractile_gym.envs fills one row per body and step) ------
# the first NT_INFO columns are the envs' common info keys, in order (envs/core.py)
T_X, T_Y = 0, 1  # barycenter position (end of the step)
T_X_VELOCITY, T_Y_VELOCITY = 2, 3  # (x - x_prev) / dt, (y - y_prev) / dt
T_CLEARANCE = 4  # nearest distance of the boundary to the support (m)
T_POWER = 5  # mean actuator power over the step, (work - work_prev) / dt (W per m depth)
T_ENERGY = 6  # mechanical energy K + U + Phi + W (J per m depth)
T_REWARD_CTRL = 7  # -ctrl_cost_weight * power+ (or |power|) / (m |g|)   (<= 0)
T_DRIVE_SCALE = 8  # factor in [0, 1] the action was scaled by to respect the stretch bound
T_COUPLE_SCALE = 9  # the factor of the reactive-couple bound (contraction mode; 1: not hit)
T_POWER_SCALE = 10  # the factor of the actuator-power bound (contraction mode; 1: not hit)
T_DISSIPATED = 11  # energy dissipated since the reset (J per m depth)
T_WORK = 12  # actuator work since the reset (J per m depth)
T_ENERGY_SCALE = 13  # max since the reset of K + |U - U0| + Phi + |W - W0| (J per m depth)
NT_INFO = 14
T_VX, T_VY = 14, 15  # barycenter velocity (end of the step)
T_REST_CLEARANCE = 16  # the body's nearest distance to the support at rest (m)
T_REWARD = 17  # the reward (written by the task's reward kernel)
T_ADHESION = 18  # the adhesion level in [0, 1] (beta_a / its level-1 value; 0 without)
NT = 19

# --- per-body values at the reset, kept by the environments (and the running scale) ---
R_GRAVITY, R_CONTACT, R_DISSIPATED, R_WORK, R_SCALE = 0, 1, 2, 3, 4
NR = 5

# --- the environments' common float parameters (one row per env) -------------------------
W_CTRL, W_WEIGHT, W_ABS_POWER, W_DT = 0, 1, 2, 3
NW = 4
