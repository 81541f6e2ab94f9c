# Paper Fig. 5b (sect. 7.4): adhesion to a vertical wall.  The rigid square of fig5_ceiling
# (same contact fields) is thrown horizontally at a wall on its left at 0.5 m/s and
# sticks; gravity now pulls along the wall, and viscous friction holds it there (it creeps
# down ~2e-6 m/s).  As the density is ramped up, the couple of the weight about the
# contact face peels the face off at its top corner A: the body suddenly detaches,
# turning clockwise, and falls.
#
# Legible and chosen values: as fig5_ceiling (same alpha_r multiples and ramp).
# Chosen here: thrown from 0.02 m; from 0.05 m it already falls 1 m/s along the wall
# before it arrives and the sudden frictional stop tips it off.
# Measured: its top corner A lifts (> 3 mm) at rho = 4.1e4 kg/m^3 (t = 2.1 s, 0.75 rho_c of
# the ceiling: peeling needs less than pulling the whole face off) and the whole face has
# left (nearest point > 3 mm) at 4.9e4 (t = 2.4 s); until then it slid ~1 mm down.
body:
  shape: square
  size: 1.0
  rigid: true
  density: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
  beta_r_over_alpha_r: 4.0
  nu_a: 6
  beta_a_over_alpha_r: 4.0e6   # 1/m^2
  nu_d: 3
  beta_d_at_d0: 3.1374e5       # Pa s/m: beta_d = 2.5099e-3 = 1e15 alpha_r
  nu_f: 6
  beta_f_at_d0: 1.5687e8       # Pa s/m: beta_f = 1.0040e-8 = 4e9 alpha_r
support:
  point: [0.0, 0.0]
  normal: [1.0, 0.0]           # a wall on the left of the body
initial:
  clearance: 0.02              # m
  velocity: [-0.5, 0.0]        # m/s, towards the wall
density_ramp:
  start: 0.5
  rate: 2.5e4
  interval: 0.01
run:
  t_end: 3.5
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.005
plots:
  title: "Fig. 5b: rigid square held on a wall by adhesion and friction, peels off as rho grows"
  points:
    A: [-0.5, 0.5]             # face on the wall, top corner
    B: [-0.5, -0.5]            # face on the wall, bottom corner
  outline_times: [0.0, 2.0, 2.4, 2.6, 2.8]
