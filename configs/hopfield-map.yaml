# Hopfield recall of sonar room maps (Jorgensen 1987; section 8.3.1, figure 8.8): five
# correlated rooms (one door, shared outer walls), each stored as the fused map of 8 sonar scans;
# the robot enters a room, scans once from the door, the network recalls the room, and the
# distance transform plans a path on the recalled map, executed on the true room. Its baselines
# are methods of their own, on the same scans and goals: configs/hopfield-map-baselines.yaml.
name: hopfield-map
section: "8.3.1"
description: >-
  Five rooms stored in a pseudo-inverse Hopfield network of 1024 units; one 45-beam door scan
  recalls the room, and a path planned on the recall is executed on the true room.
seed: 1
plant:
  kind: rooms
  count: 5
method:
  kind: hopfield-map
  rule: pseudo-inverse
  update: sync
  planner: distance-transform
evaluate: {n_targets: 600}
