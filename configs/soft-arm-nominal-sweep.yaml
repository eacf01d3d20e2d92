# The nominal-model controller over friction, the model's datasheet error and temperature
# drift, for `nrc sweep` (beside configs/soft-arm-sweep.yaml, the map's):
#
#   nrc sweep configs/soft-arm-nominal-sweep.yaml --grid plant.friction=0,0.075,0.15,0.3,0.6 \
#       --grid plant.nominal.braid_deg=0,0.5 --grid perturb.0.delta_c=0,10 --jobs 2 \
#       -m first_err_mean_mm -m pos_err_mean_mm
#
# first_err_mean_mm is the controller's error, pos_err_mean_mm after its one corrective move.
# The muscles are delta_c warmer from the first reach on. A run takes about 2 s.
name: soft-arm-nominal-sweep
description: >-
  The nominal-model controller with one corrective move at one friction level, datasheet error
  and temperature (the grid's), 500 targets one after the other.
seed: 1
plant:
  kind: soft-arm
  friction: 0.075
  nominal: {braid_deg: 0.0}
perturb:
  - {kind: temperature, at: 0, delta_c: 10}
method:
  kind: nominal-model
  correction: true
evaluate: {n_targets: 500}
