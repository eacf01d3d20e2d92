# The same controller when each camera's pixels carry 1 px of Gaussian noise: the error is now
# the triangulation error, which the analytic controller cannot do anything about.
name: analytic-ik-arm3-noisy-stereo
section: "8.1"
description: Closed-form IK through stereo triangulation with 1 px camera noise.
seed: 2
plant:
  kind: arm3
  sensor: {kind: stereo, noise_px: 1.0}
  workspace: {kind: box, lo: [0.3, -0.4, 0.2], hi: [0.8, 0.4, 0.8]}
method:
  kind: analytic-ik
  branch: elbow-up
  tolerance_mm: 5.0
evaluate:
  n_targets: 2000
