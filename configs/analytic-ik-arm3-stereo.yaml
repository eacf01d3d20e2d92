# The "perfect controller" R of eq. 8.2 on the elbow manipulator of figure 8.1, targets seen
# by the fixed stereo pair of section 8.1.1 and triangulated: with noise-free cameras and an
# exact model the hand lands on the target to rounding error.
name: analytic-ik-arm3-stereo
section: "8.1"
description: Closed-form IK through stereo triangulation; sub-micrometre with noise-free cameras.
seed: 1
plant:
  kind: arm3
  l1: 0.5
  l2: 0.5
  l3: 0.5
  sensor:
    kind: stereo
    noise_px: 0.0
  workspace:
    kind: box            # a block of targets in front of the robot, all within reach
    lo: [0.3, -0.4, 0.2]
    hi: [0.8, 0.4, 0.8]
method:
  kind: analytic-ik
  branch: elbow-up
evaluate:
  n_targets: 2000
expect:
  pos_err_max_mm: {lt: 0.001}
  success_rate: {ge: 1.0}
