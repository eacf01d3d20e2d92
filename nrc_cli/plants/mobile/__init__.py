"""The grid world of rooms (section 8.3.1, Jorgensen 1987): K rooms as occupancy grids with a
door, seen by a sonar."""
