# The rubber-muscle arm (section 8.2's closing remark; Hesselroth et al. 1994) under its
# non-adaptive controller: triangulate the target, closed-form IK, invert the nominal static
# muscle model (frictionless, at the nominal temperature), send the pressure differences; here
# with a 1-degree hysteresis loop (friction 0.075) and one corrective move.
name: soft-arm-nominal
section: "8.2"
description: >-
  The nominal-model controller of the soft arm with a 1-degree hysteresis loop, one corrective
  move, 500 targets reached one after the other.
seed: 1
plant:
  kind: soft-arm
  friction: 0.075
method:
  kind: nominal-model
  correction: true
evaluate: {n_targets: 500}
