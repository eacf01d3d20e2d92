"""The road and the car (section 8.3.2, ALVINN): the road's geometry, the pymunk vehicle, and
the plant that puts them together with the camera and the laser retina."""
