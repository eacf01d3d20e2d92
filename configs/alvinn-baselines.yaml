# ALVINN beside its baselines (section 8.3.2; Pomerleau 1989), one table: the non-neural road
# follower on the same retinas and pure pursuit on the true road (the ceiling) are methods of
# their own; on the same seed they drive the same five held-out roads as the network
# (configs/alvinn.yaml):
#
#   nrc run configs/alvinn-baselines.yaml
suite: alvinn-baselines
description: ALVINN's network beside the non-neural road follower and the pure-pursuit oracle on the same roads.
experiments:
  - config: alvinn.yaml
  - config: alvinn.yaml
    name: road-follower
    set: {method: {kind: road-follower}}
  - config: alvinn.yaml
    name: pure-pursuit-oracle
    set: {method: {kind: pure-pursuit-oracle}}
