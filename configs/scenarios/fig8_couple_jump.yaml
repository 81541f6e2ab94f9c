# Paper Fig. 8 (sect. 7.6): a soft contractile disk at rest on the floor, driven by an
# oscillating external contractile couple with fixed axes,
#     Q(t) = Q0 sin(2 pi t / T) (n x n - tau x tau),   n = (0, 1) the support normal,
# with a very large resistance to contraction mu_v, so that G follows Q almost exactly:
# G = diag(1/gamma, gamma), gamma = exp((Q0/mu_v)(1 - cos(2 pi t/T)) T/(2 pi)) pulses
# vertically between 1 and 1.1286.  The body oscillates, contracts and jumps upward.
#
# Legible: T = 0.4 s, Q0/mu_v = 0.95 1/s, mu_v "very high"; the body's c1, rho, mu are not
# given.  The couple enters the schema as qa_a = -Q0 (qa_a is the horizontal xx entry),
# so that Q > 0 elongates the relaxed shape vertically, as in the paper's Fig. 8e.
# Chosen:
#   mu_v = 1e8 Pa s, Q0 = 0.95e8 Pa: G follows Q (for this body mu_v = 1e7..1e10 give the
#     same largest lift to 0.01 %).
#   c1 = 1e4 Pa, rho = 400, mu = 100 Pa s: with these the body clearly jumps at the paper's
#     amplitude; its shear frequency (6.4 Hz) is near the 2.5 Hz drive, which it amplifies.
#     The body of Fig. 6 (c1 = 6e4) only hops at this amplitude, and its hops are sensitive
#     to the amplitude and the tolerance: docs/physics.md, "Fig. 8", gives both bodies' lift.
#   The start is the body's rest state under its weight (found by a run with mu = 3e3):
#     chi = 0.976353, lowest point at 1.29277 mm, G = I.
body:
  shape: disk
  size: 1.0
  density: 400.0
  c1: 1.0e4
  mu: 100.0
  mu_v: 1.0e8
contact:
  d0: 0.002
  nu_r: 8
drive:
  kind: couple
  qa_a: -0.95e8            # Pa: -Q0, Q0/mu_v = 0.95 1/s
  period: 0.4              # s
initial:
  clearance: 1.29277e-3    # m, rest distance of the squashed disk
  chi: 0.976353            # vertical squash under its weight
run:
  t_end: 2.5
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.002
plots:
  title: "Fig. 8: soft disk driven by a vertical contractile couple Q0 sin(2 pi t/T): it jumps"
  points:
    B: [0.0, -0.5]
    C: [0.0, 0.0]
  outline_times: [0.0, 0.2, 0.3, 0.7, 1.2, 1.6]
