# The topology-conserving map on the rubber-muscle arm (Hesselroth, Sarkar, van der Smagt &
# Schulten 1994; section 8.2's closing remark, the scheme of section 8.1.1 Approach 2): each of
# the 7 x 12 x 4 neurons over the two cameras' 4-D view learns a pressure-difference vector and
# a 3 x 4 Jacobian from retina to pressures. Exploration on the training fine move starts large
# (0.5 bar, annealed to 0.03); rates and widths anneal over 20,000 trials and then stay at
# their floors, so that the map keeps adapting; 22,000 trials in all. Each neighbour learns the
# winner's estimate carried to its own centre (neighbour_offset), and reaches are measured with
# the map's own gross-then-fine procedure, each from where the last left the arm. Here with a
# 1-degree hysteresis loop; the muscles warm by 10 degrees C at trial 22,000 (plant call
# 44,000) and the map learns on at its floors for 1,000 trials. The nominal-model controller is
# a method of its own (configs/soft-arm-nominal.yaml; experiments.yaml runs it on the warm arm).
name: soft-arm-som
section: "8.2"
description: >-
  The Ritter-Martinetz-Schulten map with pressures in place of joint angles on the soft arm with
  a 1-degree hysteresis loop, 23,000 trials (20,000 annealed, then at the floors; +10 degrees C
  at trial 22,000).
seed: 1
plant:
  kind: soft-arm
  friction: 0.075
perturb:
  - {kind: temperature, at: 44000, delta_c: 10}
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
  neighbour_offset: true
  eval_every: 250
budget: {trials: 23000}
evaluate: {n_targets: 500}
