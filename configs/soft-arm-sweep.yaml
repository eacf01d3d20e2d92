# The map on the soft arm over friction and temperature drift, for `nrc sweep` (the README's
# "when learning wins" table, with configs/soft-arm-nominal-sweep.yaml beside it):
#
#   nrc sweep configs/soft-arm-sweep.yaml --grid plant.friction=0,0.075,0.15,0.3,0.6 \
#       --grid perturb.0.delta_c=0,10 --jobs 2 -m pos_err_mean_mm -m extra_move_err_pct_L
#
# (friction 0.075 / 0.15 / 0.3 / 0.6: loops of about 1 / 2 / 4 / 8 degrees). The map is trained
# as in soft-arm-som.yaml (20,000 trials annealed), the muscles warm by delta_c at trial 22,000
# and the map learns on at its floors for 1,000 trials more before it is measured. The nominal
# model is not the map's concern (it learns the arm as it is), so that axis is the nominal
# controller's sweep alone. A run takes about 15 s on one core.
name: soft-arm-sweep
description: >-
  The map with pressures on the soft arm at one friction level, after a temperature change
  (delta_c, the grid's) at trial 22,000 and 1,000 trials of learning at the floors.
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
budget: {trials: 23000}
evaluate: {n_targets: 500}
