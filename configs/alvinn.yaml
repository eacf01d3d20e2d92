# ALVINN (Pomerleau 1989; section 8.3.2, figure 8.9): a 1217-29-46 network learns to steer a
# pymunk car from 1,200 camera + laser views (each presented 40 times) taken off the centre line
# of ten wooded training roads, the teacher pure pursuit 7 m ahead; then it drives five held-out
# roads of 2 km closed loop at 8 m/s. The non-neural road follower and the geometric oracle,
# on the same roads, are methods of their own: configs/alvinn-baselines.yaml runs all three.
name: alvinn
section: "8.3.2"
description: >-
  ALVINN's network trained on 1,200 perturbed views x 40 epochs, driving 10 km of held-out
  wooded roads at 8 m/s.
seed: 1
plant:
  kind: road-vehicle
  speed: 8.0
method:
  kind: alvinn
budget: {trials: 1200}
evaluate: {n_targets: 1200}
