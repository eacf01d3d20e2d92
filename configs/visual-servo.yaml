# Image-based visual servoing with the analytic interaction matrix on the same reaching task as
# configs/eye-in-hand.yaml: the classical baseline, with the factory models of arm and camera.
name: visual-servo
section: "8.1.1"
description: Image-based visual servo, gain 1, on the eye-in-hand task.
seed: 1
plant:
  kind: arm3
  sensor: {kind: hand-camera, focal_px: 500, width_px: 640, height_px: 480, object_radius: 0.02, goal_depth: 0.2}
  workspace: {kind: box, lo: [0.4, -0.3, 0.0], hi: [0.7, 0.3, 0.05]}
method:
  kind: visual-servo
  gain: 1.0
budget:
  trials: 100
