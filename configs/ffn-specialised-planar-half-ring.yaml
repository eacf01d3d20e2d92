# Specialised learning does not by itself keep one elbow branch. Over a half ring in front of
# the arm, a network whose joint box holds both branches (branch: free) starts with the arm
# straight; targets on either side of the axis pull the elbow opposite ways and the region
# splits between the branches, with a seam of large errors between them (see reach.png).
# branch: elbow-up cuts the box's elbow range to one half and the tanh outputs keep to it.
name: ffn-specialised-planar-half-ring
section: "8.1.1"
description: Specialised learning over a half ring with both elbow branches allowed.
seed: 1
plant:
  kind: planar-arm
  workspace: {kind: ring, r: [0.3, 0.9], angle: [-1.5707963267948966, 1.5707963267948966]}
method:
  kind: ffn-specialised
  branch: free
budget:
  trials: 200000
evaluate:
  n_targets: 5000
expect:
  elbow_up_fraction: {gt: 0.1, lt: 0.9}
