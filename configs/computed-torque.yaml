# Computed-torque control (Craig 1989, ch. 10) on the same arm and pattern: the classical
# model-based controller, with the exact model (and, in the suite, one 20% off).
name: computed-torque
section: "8.2"
description: "Computed-torque control with the exact model on the 1 : sqrt 2 : sqrt 3 pattern."
seed: 1
plant: {kind: arm3-dynamics}
method: {kind: computed-torque, model_error: 0.0}
