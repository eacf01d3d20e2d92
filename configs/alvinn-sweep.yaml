# The speed and lighting grids of ALVINN (section 8.3.2), for `nrc sweep`: the network, the
# non-neural road follower and the oracle drive the same five held-out roads (10 km) at each
# speed and lighting level; the top speed at which each keeps autonomy >= 90% is read off it.
#
#   nrc sweep configs/alvinn-sweep.yaml --grid plant.speed=1.4,5,8,10,12,14 \
#       --grid plant.lighting=standard,hard --seeds 3 --jobs 2 \
#       -m autonomy -m follower_autonomy -m interventions_per_km -m follower_interventions_per_km
#
# (1.4 m/s is the book's 5 km/h.) Each run trains the network anew (about 5 s) and drives 10 km
# three times; a 10 m/s run takes about 40 s on one core.
name: alvinn-sweep
description: >-
  ALVINN beside the non-neural follower and pure pursuit on the true road, at one speed and
  lighting level (the grid is the sweep's).
seed: 1
plant:
  kind: road-vehicle
  speed: 8.0
  lighting: standard
method:
  kind: alvinn
  baselines: true
  gif_frames: 0
budget: {trials: 1200}
evaluate: {n_targets: 1200}
