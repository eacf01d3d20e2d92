# Specialised learning on the elbow manipulator of figure 8.1, targets and hand seen by the
# fixed stereo pair and triangulated; the workspace is a block in front of the robot.
name: ffn-specialised-arm3-stereo
section: "8.1.1"
description: Specialised learning on arm3 through the stereo pair, 300,000 plant calls.
seed: 1
plant:
  kind: arm3
  sensor: {kind: stereo, noise_px: 0.0}
  workspace: {kind: box, lo: [0.3, -0.4, 0.2], hi: [0.8, 0.4, 0.8]}
method:
  kind: ffn-specialised
budget:
  trials: 300000
evaluate:
  n_targets: 2000
