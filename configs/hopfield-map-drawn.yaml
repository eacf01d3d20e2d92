# Three hand-drawn rooms (configs/rooms/*.txt: '#' occupied, '.' free, the door the free cells
# of the bottom row) instead of drawn ones; run from the repository's root.
name: hopfield-map-drawn
section: "8.3.1"
description: Three hand-drawn rooms of 20 x 20 cells stored in a pseudo-inverse Hopfield network.
seed: 1
plant:
  kind: rooms
  files: [configs/rooms/office.txt, configs/rooms/kitchen.txt, configs/rooms/study.txt]
method: {kind: hopfield-map, rule: pseudo-inverse}
evaluate: {n_targets: 200}
