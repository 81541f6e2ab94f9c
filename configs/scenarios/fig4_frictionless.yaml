# Paper Fig. 4, left column (sect. 7.3): a rigid circular cylinder (a disk of diameter L)
# dropped with its lowest point 0.15 m up and a horizontal velocity u0 = 5 m/s onto a
# frictionless support.  It bounces (impact damping takes most of the energy at the
# first impact: the rebound is ~13 mm); the horizontal velocity stays 5 m/s and it
# never spins.
#
# All values are legible: L = 1 m, d0 = 0.002 m, y0 = 0.15 m, u0 = 5 m/s, nu_r = 8,
# rho = 1e3, nu_d = 4, beta_d/d0^4 = 6.25e5 Pa s/m (beta_d = 1e-5), beta_f = 0.
body:
  shape: disk
  size: 1.0              # m, diameter L
  rigid: true
  density: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 4
  beta_d_at_d0: 6.25e5   # Pa s/m  (beta_d = 1e-5)
initial:
  clearance: 0.15        # m, lowest point above the support
  velocity: [5.0, 0.0]   # m/s
run:
  t_end: 3.0
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.005
plots:
  title: "Fig. 4 left: rigid disk dropped at 5 m/s, no friction (bounces, never spins)"
  points:
    C: [0.0, 0.0]        # centre
  outline_times: [0.0, 0.1, 0.2, 0.4]
