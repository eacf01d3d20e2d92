# A redundant 3-link planar arm has no closed-form IK for a 2-D target; damped least squares
# finds one of the infinitely many postures.
name: dls-ik-planar3
section: "8.1"
description: Levenberg-Marquardt IK on a redundant 3-link planar arm.
seed: 5
plant:
  kind: planar-arm
  lengths: [0.4, 0.35, 0.25]
method:
  kind: dls-ik
evaluate:
  n_targets: 5000
expect:
  success_rate: {ge: 0.999}
