# Damped-least-squares iterative IK on arm3 over its whole reachable workspace (targets are the
# hand positions of random postures), from the bent home posture with random restarts.
name: dls-ik-arm3
section: "8.1"
description: Levenberg-Marquardt IK on arm3 over the whole workspace.
seed: 4
plant:
  kind: arm3
method:
  kind: dls-ik
  restarts: 5
evaluate:
  n_targets: 10000
expect:
  success_rate: {ge: 0.999}
  pos_err_max_mm: {le: 0.001}
