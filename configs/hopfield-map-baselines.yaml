# The Hopfield recall of room maps beside its baselines (section 8.3.1; Jorgensen 1987), one
# table: each is a method of its own, run on the same seed, so each meets the same rooms, the
# same door scans and the same goals as the network (configs/hopfield-map.yaml):
#
#   nrc run configs/hopfield-map-baselines.yaml
#
# - nearest-map: the stored map that agrees most with the scan, the scan written over it (K N
#   values against the network's N^2 weights);
# - scan-only: planning on the scan alone, the unseen cells free, or occupied (no memory);
# - stored-map: the true room's stored map with the scan over it (told the room: the ceiling).
suite: hopfield-map-baselines
description: The pseudo-inverse Hopfield recall beside the nearest-map matcher, the scan alone and the stored map.
experiments:
  - config: hopfield-map.yaml
  - config: hopfield-map.yaml
    name: nearest-map
    set: {method: {kind: nearest-map}}
  - config: hopfield-map.yaml
    name: scan-only-free
    set: {method: {kind: scan-only, unknown: free}}
  - config: hopfield-map.yaml
    name: scan-only-occupied
    set: {method: {kind: scan-only, unknown: occupied}}
  - config: hopfield-map.yaml
    name: stored-map
    set: {method: {kind: stored-map}}
