# General learning (Psaltis et al. 1988): postures theta drawn from a box the user chooses, the
# arm moves there, the network learns (x, theta). Here the box just covers the elbow-up inverse
# of the quarter-ring operating region: the "correct choice of theta" the book warns about.
name: ffn-general-planar
section: "8.1.1"
description: General learning, sampling a joint box that just covers the inverse of the region.
seed: 1
plant:
  kind: planar-arm
  workspace: {kind: ring, r: [0.3, 0.9], angle: [0.0, 1.5707963267948966]}
method:
  kind: ffn-general
  hidden: [128, 128]
  sample_lower: [0.45, -2.53]
  sample_upper: [2.84, -0.90]
budget:
  trials: 500000
evaluate:
  n_targets: 5000
