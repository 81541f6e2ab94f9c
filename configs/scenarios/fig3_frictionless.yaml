# Paper Fig. 3, left column (sect. 7.2): a rigid "cube" (a square of edge L in the plane)
# released at rest balanced on its edge A, slightly off the unstable equilibrium
# (theta0 = 0.99 pi/4), on a frictionless support.  It falls clockwise onto its face,
# B bounces, and it settles flat at d0, slightly above A's initial height.  Without
# friction every traction is normal to the support, so the centre moves exactly
# vertically while edge A slides leftward (about 0.49 m).
#
# All values are legible in the paper: L = 1 m, d0 = 0.002 m, nu_r = 8, rho = 1e3,
# nu_d = 2, beta_d/d0^2 = 2.5e5 Pa s/m (beta_d = 1), beta_f = 0.
# Chosen here: rho_g = 9.81 and the start height.  "Edge A at its own equilibrium height"
# is the distance at which repulsion on the two faces meeting at A carries the weight
# at theta0: 7.2312e-4 m for the calibrated alpha_r (found by bisection of the contact
# force; the drop from any other height would add a small vertical bounce).
body:
  shape: square
  size: 1.0              # m, edge L
  rigid: true
  density: 1.0e3         # kg/m^3
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 2
  beta_d_at_d0: 2.5e5    # Pa s/m  (beta_d = 1)
initial:
  angle: 0.7775441817    # rad, 0.99 pi/4: edge A (corner [-0.5, -0.5]) lowest
  clearance: 7.2312e-4   # m, A's equilibrium height at this angle
run:
  t_end: 3.0
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.005
plots:
  title: "Fig. 3 left: rigid square falls off its edge A, no friction (centre moves vertically)"
  points:
    A: [-0.5, -0.5]      # the edge it starts on
    B: [0.5, -0.5]       # the edge that lands
  outline_times: [0.0, 0.6, 0.8, 0.9, 3.0]
