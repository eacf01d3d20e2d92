# Wear and tear, the chapter's reason to learn at all: after 150,000 plant calls the forearm
# becomes 5% longer. Specialised learning keeps learning (learning-curve points every 250
# calls show the recovery); the analytic controller's factory model does not know. The
# controller measured is the raw network (average: 0): an averaged copy of the weights is more
# precise when nothing changes but lags a change by about 1/(1 - average) updates.
name: ffn-specialised-planar-wear
section: "8.1.1"
description: Specialised learning meets a 5% longer forearm after 150,000 plant calls.
seed: 1
plant:
  kind: planar-arm
  workspace: {kind: ring, r: [0.3, 0.9], angle: [0.0, 1.5707963267948966]}
method:
  kind: ffn-specialised
  eval_every: 250
  average: 0.0
budget:
  trials: 200000
perturb:
  - {kind: link-length, at: 150000, link: 2, scale: 1.05}
evaluate:
  n_targets: 5000
expect:
  recovered: {ge: 1}
  recover_plant_calls: {le: 5000}
