# Indirect learning (Psaltis et al. 1988, figure 8.2): the network is trained to map x', where
# its own answer took the hand, back onto that answer. With the output layer initialised at an
# ordinary scale its outputs start spread over the joint box and it learns the inverse; with a
# small initial output gain (set init_gain: 0.01) it starts nearly constant and collapses.
name: ffn-indirect-planar
section: "8.1.1"
description: Indirect learning from an ordinary initialisation (healthy).
seed: 1
plant:
  kind: planar-arm
  workspace: {kind: ring, r: [0.3, 0.9], angle: [0.0, 1.5707963267948966]}
method:
  kind: ffn-indirect
  init_gain: 1.0
budget:
  trials: 200000
evaluate:
  n_targets: 5000
