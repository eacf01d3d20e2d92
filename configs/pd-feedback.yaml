# The feedback loop of figure 8.5 alone: T = K_p (theta_d - theta) + K_v (theta_d' - theta'),
# the book's gains, following the 1 : sqrt 2 : sqrt 3 sinusoid pattern on the default arm
# (uniform rods of 5, 3 and 2 kg). The baseline feedback-error learning is measured against.
name: pd-feedback
section: "8.2"
description: "PD feedback alone on the 1 : sqrt 2 : sqrt 3 pattern."
seed: 1
plant: {kind: arm3-dynamics}
method: {kind: pd-feedback}
