# General learning for the first 10% of the plant calls (sampling the box that covers the
# inverse of the region), then specialised learning with a fresh optimiser that warms up.
name: ffn-hybrid-planar
section: "8.1.1"
description: General then specialised learning, 500,000 plant calls.
seed: 1
plant:
  kind: planar-arm
  workspace: {kind: ring, r: [0.3, 0.9], angle: [0.0, 1.5707963267948966]}
method:
  kind: ffn-hybrid
  hidden: [128, 128]
  general_share: 0.1
  sample_lower: [0.45, -2.53]
  sample_upper: [2.84, -0.90]
  switch_lr: 0.005
budget:
  trials: 500000
evaluate:
  n_targets: 5000
