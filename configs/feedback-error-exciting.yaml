# Feedback-error learning on a persistently exciting pattern: two incommensurate sinusoids per
# joint instead of one, so that accelerations and squared velocities are no longer fixed
# functions of the joint angles. The frozen neurons are then tested on a different, faster
# pattern and on point-to-point moves, and the learned weights compared with the true ones.
name: feedback-error-exciting
section: "8.2"
description: Feedback-error learning on two sinusoids per joint, tested frozen on novel trajectories.
seed: 1
plant: {kind: arm3-dynamics}
method:
  kind: feedback-error
  trajectory:
    kind: sinusoids
    offset: [0.0, 0.6, -1.2]
    amplitude: [[0.5, 0.3], [0.25, 0.15], [0.3, 0.2]]
    omega: [[1.3, 2.9], [1.7, 3.4], [2.3, 3.9]]
    phase: [[0.0, 0.7], [1.1, 0.2], [0.4, 1.9]]
budget:
  trials: 1200
expect:
  fast_share_j1: {le: 0.02}
  fast_share_j2: {le: 0.02}
  fast_share_j3: {le: 0.02}
  moves_share_j1: {le: 0.02}
  moves_share_j2: {le: 0.02}
  moves_share_j3: {le: 0.02}
  weight_err_max_pct: {le: 2.0}
