# Psaltis et al.'s 2-D task: a two-link planar arm of 2 x 0.5 m, targets from a box that
# overhangs the reachable disc, so some targets cannot be reached and must be reported so.
name: analytic-ik-planar
section: "8.1"
description: Closed-form IK of the 2-link planar arm; unreachable targets are declined, not faked.
seed: 3
plant:
  kind: planar-arm
  lengths: [0.5, 0.5]
  workspace: {kind: box, lo: [-1.1, -1.1], hi: [1.1, 1.1]}
method:
  kind: analytic-ik
evaluate:
  n_targets: 2000
expect:
  pos_err_max_mm: {lt: 0.001}
  success_rate: {ge: 1.0}
