# The planners on the true rooms (section 8.3.1): the distance transform and A* against the
# grid optimum, the potential field's local minima, and annealing's settling trials (Jorgensen's
# "more than 1000") on a pinned 5,000-trial schedule, T0 = 5 to 0.02.
name: path-planning
section: "8.3.1"
description: Distance transform, A*, potential field and annealing path relaxation from the door of five rooms.
seed: 1
plant: {kind: rooms, count: 5}
method: {kind: path-planning, sa_trials: 5000, sa_t0: 5.0, sa_t1: 0.02, sa_problems: 30}
evaluate: {n_targets: 150}
