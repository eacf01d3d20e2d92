# Kawato, Furukawa & Suzuki's feedback-error learning (section 8.2): three neurons over the
# subsystems of table 8.1 (corrected), trained online for 20 simulated minutes on the repetitive
# pattern sin(omega_k t), omega_1 : omega_2 : omega_3 = 1 : sqrt 2 : sqrt 3, with the feedback
# torque as the error of the delta rule (eq. 8.11) at every 1 ms step.
name: feedback-error
section: "8.2"
description: "Feedback-error learning on the 1 : sqrt 2 : sqrt 3 pattern, 20 simulated minutes."
seed: 1
plant: {kind: arm3-dynamics}
method:
  kind: feedback-error
  trajectory: {kind: kawato, offset: [0.0, 0.6, -1.2], amplitude: [0.8, 0.4, 0.5], omega1: 2.0}
budget:
  trials: 1200   # simulated seconds
expect:
  # the book: the feedback torque nearly vanishes within 20 minutes ...
  share_j1: {le: 0.05}
  share_j2: {le: 0.05}
  share_j3: {le: 0.05}
  # (experiments.yaml adds: the RMS tracking error at most 10% of PD feedback alone's)
