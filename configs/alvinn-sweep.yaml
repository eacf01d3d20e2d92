# The speed and lighting grids of ALVINN (section 8.3.2), for `nrc sweep`: the network, the
# non-neural road follower and the oracle (each a method of its own, the grid's method.kind)
# drive the same five held-out roads (10 km) at each speed and lighting level; the top speed at
# which each keeps autonomy >= 90% is read off it.
#
#   nrc sweep configs/alvinn-sweep.yaml --grid method.kind=alvinn,road-follower,pure-pursuit-oracle \
#       --grid plant.speed=1.4,5,8,10,12,14 --grid plant.lighting=standard,hard --seeds 3 --jobs 2 \
#       -m autonomy -m interventions_per_km
#
# (1.4 m/s is the book's 5 km/h.) Each run drives the 10 km; a network run also trains anew
# first (about 5 s).
name: alvinn-sweep
description: >-
  ALVINN, the non-neural follower or pure pursuit on the true road (the grid's method.kind), at
  one speed and lighting level (the grid is the sweep's).
seed: 1
plant:
  kind: road-vehicle
  speed: 8.0
  lighting: standard
method:
  kind: alvinn
  gif_frames: 0
budget: {trials: 1200}
evaluate: {n_targets: 1200}
