# Paper Fig. 9 (sect. 7.6): a soft contractile disk driven by a prescribed isochoric
# relaxed shape G = R(a) diag(gamma, 1/gamma) R(a)^T, gamma(t) = 1 + (gamma0 - 1)
# sin(2 pi t/T), its eigenvector rotating at a constant rate 0.87 pi / T.  G pulses with
# a turning axis (it does not rotate the relaxed shape).  On a rough support the body
# starts oscillating and moves left, rolling and crawling, with small hops (the lowest
# point up to ~0.11 m): x = -1.59 m after 10 s (after a first ~0.2 m to the right).
#
# Legible: gamma0 = 1.2; T = 1.15 s (or 1.1 s, illegible); spin 0.87 pi / T (the digits are
# uncertain); the body's parameters are not given.
# Chosen: T = 1.15 s and spin = 0.87 pi / T = 2.3767 rad/s (as printed); Fig. 6's body
#   (c1 = 6e4 Pa, rho = 400, mu = 100 Pa s); mu_v = 1e3 Pa s (G is prescribed: mu_v only
#   sets the reactive couple Q and the power); friction nu_f = 6, beta_f/d0^6 = 1.6e10
#   Pa s/m (Fig. 4's); starting at 1.3 mm, about where the disk rests.
#   tol = 5e-7 keeps the energy residual (4e-6) inside 1e-5.
body:
  shape: disk
  size: 1.0
  density: 400.0
  c1: 6.0e4
  mu: 100.0
  mu_v: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
  nu_f: 6
  beta_f_at_d0: 1.6e10     # Pa s/m
drive:
  kind: rotating_contraction
  gamma0: 1.2
  period: 1.15             # s
  spin: 2.3766831379       # rad/s = 0.87 pi / 1.15
initial:
  clearance: 0.0013
run:
  t_end: 10.0
  output_interval: 0.01
  tol: 5.0e-7
plots:
  title: "Fig. 9: soft disk with a pulsing, turning relaxed shape crawls left on a rough floor"
  points:
    B: [0.0, -0.5]         # bottom point at the start
    C: [0.0, 0.0]
  outline_times: [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
