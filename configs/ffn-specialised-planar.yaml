# Specialised learning (Psaltis et al. 1988, figure 8.3) on their 2-D task: a two-link planar
# arm of 2 x 0.5 m, targets over the quarter ring 0.3-0.9 m. The positioning error x - x' is
# back-propagated through the plant's Jacobian (eq. 8.5) into a network with two hidden layers,
# trained by Adam with a decaying learning rate. `through: transpose` is the book's rule, the
# gradient J^T eps; `through: damped-inverse` sends the damped least-squares joint correction
# back instead (nrc's variant; see the suite).
name: ffn-specialised-planar
section: "8.1.1"
description: Specialised learning on the 2-link planar arm, analytic Jacobian, 500,000 plant calls.
seed: 1
plant:
  kind: planar-arm
  lengths: [0.5, 0.5]
  workspace: {kind: ring, r: [0.3, 0.9], angle: [0.0, 1.5707963267948966]}
method:
  kind: ffn-specialised
  jacobian: analytic
  through: transpose
  hidden: [128, 128]
  optimizer: adam
  lr: 0.005
  lr_final: 5.0e-5
  batch: 8
budget:
  trials: 500000
evaluate:
  n_targets: 5000
expect:
  pos_err_mean_mm: {le: 1.0}
