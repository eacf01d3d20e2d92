# The eye-in-hand controller of van der Smagt & Kröse (1991), section 8.1.1: a camera in arm3's
# hand looking straight down; a sphere of 2 cm radius lies somewhere on the table; a reach starts
# from a random posture that sees it and ends when it is at the image centre (within 1 px) at the
# size it has from 20 cm (within 0.5 px), after 20 steps, or when it is lost from view. The
# network learns online from its own moves (the book's six steps), no teacher.
name: eye-in-hand
section: "8.1.1"
description: The eye-in-hand learner, 100 reaches from scratch.
seed: 1
plant:
  kind: arm3
  sensor: {kind: hand-camera, focal_px: 500, width_px: 640, height_px: 480, object_radius: 0.02, goal_depth: 0.2}
  workspace: {kind: box, lo: [0.4, -0.3, 0.0], hi: [0.7, 0.3, 0.05]}
method:
  kind: ffn-eye-in-hand
  features: camera
  odd: true
budget:
  trials: 100
expect:
  success_rate_from_5: {ge: 0.95}
  success_rate_50_100: {ge: 0.99}
  steps_31_40: {le: 3}
  hand_err_median_mm: {le: 2}
  hand_err_p95_mm: {le: 4}
