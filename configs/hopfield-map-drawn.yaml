# Three hand-drawn rooms (configs/rooms/*.txt: '#' occupied, '.' free, the door the free cells
# of the bottom row) instead of drawn ones. A spec's file paths are relative to its own folder.
name: hopfield-map-drawn
section: "8.3.1"
description: Three hand-drawn rooms of 20 x 20 cells stored in a pseudo-inverse Hopfield network.
seed: 1
plant:
  kind: rooms
  files: [rooms/office.txt, rooms/kitchen.txt, rooms/study.txt]  # relative to this file's folder
method: {kind: hopfield-map, rule: pseudo-inverse}
evaluate: {n_targets: 200}
