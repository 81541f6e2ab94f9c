# Rigid disk dropped with a horizontal velocity: the paper's Fig. 4 (right).
# Impact damping and viscous friction make the disk start rolling at the first impact:
# the spin jumps, the horizontal speed drops, and the spin then decays slowly.
body:
  shape: disk
  size: 1.0            # m, diameter
  rigid: true
  density: 1.0e3       # kg/m^3
contact:
  d0: 0.002            # m, rest distance of a flat face (alpha_r calibrated from it)
  nu_r: 8
  nu_d: 4
  beta_d_at_d0: 6.25e5 # Pa s/m  (beta_d = 1e-5)
  nu_f: 6
  beta_f_at_d0: 1.6e10 # Pa s/m  (beta_f = 1.024e-6, the paper's "1e-6")
initial:
  clearance: 0.15      # m, lowest point above the support
  velocity: [5.0, 0.0] # m/s
run:
  t_end: 2.0
  output_interval: 0.005
