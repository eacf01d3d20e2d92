# The topology-conserving map of Ritter, Martinetz & Schulten (1989): a 7 x 12 x 4 lattice of
# neurons, each with a retinal weight w (the two cameras' image coordinates), a posture theta and
# a Jacobian A, learns two-camera reaching with arm3 from its own gross and fine moves
# (eqs. 8.7-8.9). The workspace is a block in front of the robot, reachable elbow up, whose
# sides (0.35 x 0.6 x 0.2 m) follow the lattice's 7 : 12 : 4; its linear size L is 0.6 m.
name: som-jacobian
section: "8.1.1"
description: Kohonen lattice with per-neuron postures and Jacobians, 30,000 trials.
seed: 1
plant:
  kind: arm3
  sensor: {kind: stereo, noise_px: 0.0}
  workspace: {kind: box, lo: [0.4, -0.3, 0.3], hi: [0.75, 0.3, 0.5]}
method:
  kind: som-jacobian
  shape: [7, 12, 4]
  neighbourhood: true
budget:
  trials: 30000
evaluate:
  n_targets: 5000
expect:
  pos_err_pct_L: {le: 0.3}
  limit_ratio: {le: 1.5}
