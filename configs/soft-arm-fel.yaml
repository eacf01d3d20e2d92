# Feedback-error learning on the rubber-muscle arm (section 8.2, figure 8.5, eq. 8.11; Kawato et
# al. 1987 on Hesselroth et al.'s plant): the elbow in motion (inertia 0.058 kg m^2, damping
# ratio 0.1, a 4-degree hysteresis loop as stick-slip friction, the pressures 50 ms behind the
# command), following phi_d = 0.1 + 0.45 sin(pi t) rad (0.5 Hz) for 300 periods. The PD loop on
# the pressure difference (K_p 3 bar/rad, K_d 0.2 bar s/rad) trains a feed-forward command from
# 300 random cosine features of the desired state; `--set method.learn=false` is the PD loop
# alone (the suite runs both and compares them).
name: soft-arm-fel
section: "8.2"
description: >-
  Feedback-error learning of a feed-forward pressure command for the soft arm's elbow (4-degree
  loop, 50 ms pressure lag, 0.5 Hz swing, K_p 3 bar/rad).
seed: 1
plant:
  kind: soft-arm
  friction: 0.3
  dynamics: {joint: 3, damping_ratio: 0.1, lag_s: 0.05}
method:
  kind: muscle-feedback-error
  kp: 3.0
  kd: 0.2
  features: 300
  eta: 0.5
  period_s: 2.0
budget: {trials: 300}
