# The topology-conserving map on the rubber-muscle arm (Hesselroth, Sarkar, van der Smagt &
# Schulten 1994; section 8.2's closing remark, the scheme of section 8.1.1 Approach 2): each of
# the 7 x 12 x 4 neurons over the two cameras' 4-D view learns a pressure-difference vector and
# a 3 x 4 Jacobian from retina to pressures. Exploration on the training fine move starts large
# (0.5 bar, annealed to 0.03); rates and widths anneal over 20,000 trials and then stay at
# their floors, so that the map keeps adapting; 22,000 trials in all. Here with a 1-degree
# hysteresis loop.
name: soft-arm-som
description: >-
  The Ritter-Martinetz-Schulten map with pressures in place of joint angles on the soft arm with
  a 1-degree hysteresis loop, 22,000 trials (20,000 annealed, 2,000 at the floors).
seed: 1
plant:
  kind: soft-arm
  friction: 0.075
method:
  kind: som-jacobian
  shape: [7, 12, 4]
  gamma: [0.5, 0.02]
  sigma: [3.0, 0.6]
  gamma_out: [0.5, 0.08]
  sigma_out: [3.0, 0.6]
  explore: [0.5, 0.03]
  theta_lower: [-1.5, -1.5, -1.5]
  theta_upper: [1.5, 1.5, 1.5]
  anneal_trials: 20000
  wh_eps_px: 1.0
budget: {trials: 22000}
evaluate: {n_targets: 500}
