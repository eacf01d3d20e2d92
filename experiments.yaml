# The nrc suite: every claim of the chapter that nrc reproduces, runnable in one command:
#   nrc run experiments.yaml
# Each entry names an experiment file in configs/ (optionally renamed and overridden with
# `set:`), or is an experiment written inline.
suite: nrc
description: Reproductions of Kröse & van der Smagt, ch. 8 "Robot Control", and the papers it cites.
experiments:
  # Analytic baselines (chapter introduction; section 8.1, eq. 8.2)
  - config: configs/analytic-ik-arm3-stereo.yaml
  # -- eq. 8.2's controller through noisy cameras: its whole error is the error of locating the
  #    target (the closed form on the factory model is exact), to within the IK's 1e-9 m
  - config: configs/analytic-ik-arm3-noisy-stereo.yaml
    set:
      seeds: 5
      expect.pos_err_mean_mm: {le: {metric: target_est_err_mean_mm, times: 1.001}, over: mean}
  - config: configs/analytic-ik-planar.yaml
  # -- the damped least-squares solver reaches every target to its 1 um tolerance, on every seed
  - config: configs/dls-ik-arm3.yaml
    set: {seeds: 5, expect.success_rate.over: min, expect.pos_err_max_mm.over: max}
  - config: configs/dls-ik-planar3.yaml

  # Feed-forward controllers (section 8.1.1, Approach 1; Psaltis, Sideris & Yamamura 1988)
  # -- specialised learning: the budget, the optimiser and the depth
  # -- claims near their bound are judged over 5 seeds (errors by their geometric mean and its bound)
  - config: configs/ffn-specialised-planar.yaml
    set:
      seeds: 5
      expect.pos_err_mean_mm.over: mean
      expect.pos_err_mean_mm.known: >-
        the book's rule (J^T epsilon through the plant) lands at about 1 mm in 500,000 plant
        calls: the median of seeds 1-5 is 1.011 mm, a hair over the bound (0.885 to 1.057 mm)
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-2m
    set:
      budget.trials: 2000000
      expect:
        pos_err_mean_mm:
          le: 0.5
          known: >-
            J^T epsilon through the plant reaches 0.69 mm in 2 million plant calls; the damped
            least-squares correction (ffn-specialised-planar-dls-2m) meets the bound with 0.45 mm
  # -- the same with the damped-inverse error through the plant (nrc's variant of the rule)
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-dls
    set: {method.through: damped-inverse}
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-dls-2m
    set:
      method.through: damped-inverse
      budget.trials: 2000000
      expect: {pos_err_mean_mm: {le: 0.5}}
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-sgd
    set:
      method.optimizer: sgd
      method.lr: 0.05
      method.lr_final: 5.0e-4
      expect: {pos_err_mean_mm: {gt: 1.0}}
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-1-layer
    set:
      method.hidden: [128]
      expect: {pos_err_mean_mm: {gt: 1.0}}
  # -- the elbow branch: split between both when free, kept when chosen
  - config: configs/ffn-specialised-planar-half-ring.yaml
  - config: configs/ffn-specialised-planar-half-ring.yaml
    name: ffn-specialised-planar-half-ring-elbow-up
    set:
      method.branch: elbow-up
      expect:
        elbow_up_fraction: {ge: 1.0}
        pos_err_mean_mm: {lt: {of: ffn-specialised-planar-half-ring}}
  # -- the measured Jacobian (eq. 8.6) at 4x the plant calls reaches the analytic one's accuracy
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-fd
    set:
      method.jacobian: finite-difference
      budget.trials: 2000000
      seeds: 5
      expect:
        pos_err_mean_mm:
          le: {of: ffn-specialised-planar}
          over: mean
  # -- general learning: the choice of theta
  # -- general learning on the operating region: less accurate there than specialised learning,
  #    which learns where the targets are, not where the sampled postures happen to put the hand
  #    (Psaltis, Sideris & Yamamura 1988, the argument for specialised learning)
  - config: configs/ffn-general-planar.yaml
    set:
      expect.pos_err_mean_mm: {gt: {of: ffn-specialised-planar}}
  - config: configs/ffn-general-planar.yaml
    name: ffn-general-planar-real-ranges
    set:
      plant.lower: [-3.141592653589793, -3.141592653589793]
      plant.upper: [3.141592653589793, 0.0]
      method.sample_lower: null
      method.sample_upper: null
      expect:
        pos_err_mean_mm: {ge: {of: ffn-specialised-planar, times: 10}}
  - config: configs/ffn-general-planar.yaml
    name: ffn-general-planar-both-branches
    set:
      method.branch: free
      method.sample_lower: [-1.3, -2.55]
      method.sample_upper: [2.85, 2.55]
      expect:
        pos_err_mean_mm:
          ge: {metric: averaged_branches_err_mean_mm, times: 0.8}
          le: {metric: averaged_branches_err_mean_mm, times: 1.2}
        elbow_bend_ratio: {lt: 0.2}
  # -- indirect learning: healthy from an ordinary start, collapsed from a near-constant one
  - config: configs/ffn-indirect-planar.yaml
    set:
      expect: {collapse_spread_ratio: {gt: 0.5}}
  - config: configs/ffn-indirect-planar.yaml
    name: ffn-indirect-planar-collapsed
    set:
      method.init_gain: 0.01
      expect: {collapse_spread_ratio: {lt: 0.1}}
      expect_status: collapsed
  # -- hybrid: general first, then specialised, at the default budget and at 100,000 calls
  - config: configs/ffn-hybrid-planar.yaml
    set:
      seeds: 5
      expect:
        pos_err_mean_mm:
          lt: {of: ffn-specialised-planar}
          over: mean
          known: >-
            general learning first pays off early (6.0 vs 7.8 mm at 100,000 calls) but the calls it
            spends are missed at the end: 1.26 vs 1.01 mm at 500,000
  - config: configs/ffn-specialised-planar.yaml
    name: ffn-specialised-planar-100k
    set: {budget.trials: 100000, expect: {}}
  - config: configs/ffn-hybrid-planar.yaml
    name: ffn-hybrid-planar-100k
    set:
      budget.trials: 100000
      expect:
        pos_err_mean_mm: {lt: {of: ffn-specialised-planar-100k}}
  # -- wear and tear: a 5% longer forearm
  - config: configs/ffn-specialised-planar-wear.yaml
  - name: analytic-ik-planar-wear
    description: The analytic controller keeps its factory model when the forearm grows 5%.
    section: "8.1.1"
    seed: 1
    plant:
      kind: planar-arm
      workspace: {kind: ring, r: [0.3, 0.9], angle: [0.0, 1.5707963267948966]}
    method: {kind: analytic-ik}
    perturb:
      - {kind: link-length, at: 150000, link: 2, scale: 1.05}
    evaluate: {n_targets: 5000}
    expect:
      pos_err_mean_mm: {gt: {of: ffn-specialised-planar-wear, metric: err_before_perturb_mm, times: 2}}
  # -- the same controllers on arm3, seen through the stereo pair: the output layer spans the
  #    elbow-up joint box, so every posture it gives is elbow up (the branch is a design choice
  #    the book's figure 8.1 arm needs: its two branches reach the same targets)
  - config: configs/ffn-specialised-arm3-stereo.yaml
    set:
      expect.elbow_up_fraction: {ge: 1.0}

  # Eye-in-hand (section 8.1.1; van der Smagt & Kröse 1991)
  # -- the learner against the servo, and against its own ablations (nrc's choices, documented in
  #    methods/reaching/eye_in_hand.py: raw image features make depth enter only through the
  #    size; an output that is not odd in x dithers near the goal): both take more steps
  - config: configs/eye-in-hand.yaml
    set:
      seeds: 5
      expect.success_rate_from_5.over: mean
      expect.success_rate_50_100.over: min
      expect.steps_31_40.over: mean
      expect.hand_err_median_mm.over: mean
      expect.hand_err_p95_mm.over: mean
      expect.steps_steady:
        le: {of: visual-servo}
        over: mean
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-raw-features
    set: {method.features: raw, expect: {steps_steady: {gt: {of: eye-in-hand}}}}
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-not-odd
    set: {method.odd: false, expect: {steps_steady: {gt: {of: eye-in-hand}}}}
  - config: configs/visual-servo.yaml
  # -- with half the gain the servo's error decays half as fast per step (exponential
  #    convergence at the rate of the gain: Espiau, Chaumette & Rives 1992), so more steps
  - config: configs/visual-servo.yaml
    name: visual-servo-gain-0.5
    set: {method.gain: 0.5, expect: {steps_steady: {gt: {of: visual-servo}}}}
  # -- the traditional pipeline with exact nominal models: measure, reconstruct, move, in one
  #    move (section 8.1)
  - config: configs/visual-servo.yaml
    name: reconstruct-ik
    set: {method: {kind: reconstruct-ik}, expect: {steps_steady: {le: 1.0}, success_rate: {ge: 1.0}}}
  # -- small changes after 100 reaches are absorbed even by a frozen controller. Wear runs on the
  #    plant's own clock, plant calls: with seed 1 the learner's first 100 reaches make 377 plant
  #    calls, the servo's 329 and reconstruct-ik's 100, so at: 377, 329 and 100 are "after reach
  #    100" for each (the first 100 reaches of a 200-reach run are those of the 100-reach run)
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-frozen-focal-0.9
    set: &frozen_small
      budget.trials: 200
      method.freeze_at: 100
      perturb: [{kind: hand-camera, at: 377, focal_scale: 0.9}]
      expect: {success_rate_50_after_perturb: {ge: 0.95, trials: 50}}
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-frozen-focal-1.1
    set:
      <<: *frozen_small
      perturb: [{kind: hand-camera, at: 377, focal_scale: 1.1}]
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-frozen-tilt-5
    set:
      <<: *frozen_small
      perturb: [{kind: hand-camera, at: 377, tilt_deg: 5}]
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-frozen-forearm-5pct
    set:
      <<: *frozen_small
      perturb: [{kind: link-length, at: 377, link: 3, scale: 1.05}]
  # -- a camera rolled about its optical axis defeats a fixed controller; the learner recovers
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-roll-90
    set: &roll90
      budget.trials: 200
      perturb: [{kind: hand-camera, at: 377, roll_deg: 90}]
      expect: {recover_trials: {le: 50}, recovered: {ge: 1}}
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-frozen-roll-90
    set:
      <<: *roll90
      method.freeze_at: 100
      expect: {success_rate_50_after_perturb: {lt: 0.5, trials: 50}}
  - config: configs/visual-servo.yaml
    name: visual-servo-roll-90
    set:
      <<: *roll90
      perturb: [{kind: hand-camera, at: 329, roll_deg: 90}]
      expect: {success_rate_50_after_perturb: {lt: 0.5, trials: 50}}
  - config: configs/visual-servo.yaml
    name: reconstruct-ik-roll-90
    set:
      <<: *roll90
      method: {kind: reconstruct-ik}
      perturb: [{kind: hand-camera, at: 100, roll_deg: 90}]
      expect: {success_rate_50_after_perturb: {lt: 0.5, trials: 50}}
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-roll-45
    set:
      <<: *roll90
      perturb: [{kind: hand-camera, at: 377, roll_deg: 45}]
      # the learner keeps adapting (van der Smagt & Kröse 1991): after a 45 degree roll it does
      # better than the same learner frozen and than the servo on its nominal model
      expect:
        recovered: {ge: 1}
        success_rate_50_after_perturb:
          gt: {of: eye-in-hand-frozen-roll-45}
          ge: {of: visual-servo-roll-45}
          trials: 50
  - config: configs/eye-in-hand.yaml
    name: eye-in-hand-frozen-roll-45
    set:
      <<: *roll90
      method.freeze_at: 100
      perturb: [{kind: hand-camera, at: 377, roll_deg: 45}]
      expect: {}
  - config: configs/visual-servo.yaml
    name: visual-servo-roll-45
    set:
      <<: *roll90
      perturb: [{kind: hand-camera, at: 329, roll_deg: 45}]
      expect: {}

  # Topology-conserving map (section 8.1.1, Approach 2; Ritter, Martinetz & Schulten 1989)
  # -- and the book's local-versus-global point: with the same 60,000 plant moves the map of
  #    local linear models beats one global network trained by specialised learning
  # -- over 10 seeds: no failed run (every seed within 0.3% of L), and the mean's other claims
  - config: configs/som-jacobian.yaml
    set:
      seeds: 10
      expect.pos_err_pct_L.over: all
      expect.limit_ratio.over: mean
      expect.pos_err_mean_mm: {lt: {of: ffn-specialised-som-workspace}, over: mean}
  - config: configs/som-jacobian.yaml
    name: som-jacobian-6000
    set:
      budget.trials: 6000
      expect:
        pos_err_pct_L: {le: 0.5, lt: {of: som-jacobian-delta-6000}}
        extra_move_err_pct_L: {le: 0.05}
  - config: configs/som-jacobian.yaml
    name: som-jacobian-delta-6000
    set: {budget.trials: 6000, method.neighbourhood: false, expect: {}}
  # -- one pixel of noise puts the triangulated target itself 0.59% of L off with these cameras,
  #    a floor no controller that sees the target through them beats: the map stays within 2x
  #    of the analytic controller through the same noisy cameras
  - config: configs/som-jacobian.yaml
    name: som-jacobian-noise-1px
    set:
      plant.sensor.noise_px: 1.0
      expect: {pos_err_mean_mm: {le: {of: analytic-ik-som-noise-1px, times: 2}}}
  - config: configs/som-jacobian.yaml
    name: analytic-ik-som-noise-1px
    set: {plant.sensor.noise_px: 1.0, method: {kind: analytic-ik, branch: elbow-up}, expect: {}}
  # -- the book's rule without exploration: A at zero learns nothing, and theta* = theta_k, so
  #    the neighbourhoods pull every posture onto one: a collapse, detected and reported
  - config: configs/som-jacobian.yaml
    name: som-jacobian-book-rule-6000
    set: {budget.trials: 6000, method.explore: [0.0, 0.0], expect: {}, expect_status: collapsed}
  # -- wear and tear: the upper arm grows 5% after 20,000 trials (40,000 plant calls: the plant's
  #    clock; a trial is a gross and a fine move)
  - config: configs/som-jacobian.yaml
    name: som-jacobian-wear
    set:
      method.eval_every: 100
      perturb: [{kind: link-length, at: 40000, link: 2, scale: 1.05}]
      expect: {recovered: {ge: 1}}
  # -- the baselines on the same targets: analytic IK through triangulation, and specialised
  #    learning with the same number of plant moves (two per trial)
  - config: configs/som-jacobian.yaml
    name: analytic-ik-som-workspace
    set: {method: {kind: analytic-ik, branch: elbow-up}, expect: {pos_err_max_mm: {lt: 0.001}}}
  - config: configs/som-jacobian.yaml
    name: ffn-specialised-som-workspace
    set: {method: {kind: ffn-specialised}, budget.trials: 60000, expect: {}}
  # == section 8.2: feedback-error learning of inverse dynamics (Kawato, Furukawa & Suzuki 1987)
  # -- the baseline: the PD loop of figure 8.5 alone, the book's gains
  - config: configs/pd-feedback.yaml
  # -- the book's claim: on the 1 : sqrt 2 : sqrt 3 pattern the feedback torque is nearly gone
  #    within 20 simulated minutes (share <= 5% on every joint) and the tracking error <= 10%
  #    of PD alone's. Then what the book does not say: the neurons, frozen, on a different,
  #    faster pattern and on point-to-point moves (shares > 2%), and their weights against the
  #    true ones (> 2% off)
  - config: configs/feedback-error.yaml
    set:
      expect:
        share_j1: {le: 0.05}
        share_j2: {le: 0.05}
        share_j3: {le: 0.05}
        rms_err_j1_mrad: {le: {of: pd-feedback, times: 0.1}}
        rms_err_j2_mrad: {le: {of: pd-feedback, times: 0.1}}
        rms_err_j3_mrad: {le: {of: pd-feedback, times: 0.1}}
        fast_share_max: {gt: 0.02}
        moves_share_max: {gt: 0.02}
        weight_err_max_pct: {gt: 2.0}
  # -- the fix the issue proposes: a persistently exciting pattern (two incommensurate sinusoids
  #    per joint); frozen shares <= 2% on the novel trajectories, weights within 2%. With the
  #    book's delta rule (each subsystem scaled to RMS 1) ...
  - config: configs/feedback-error-exciting.yaml
    set:
      expect.fast_share_j1.known: &slow-delta >-
        the book's delta rule with one rate has not converged in 20 simulated minutes: after RMS
        scaling the subsystems' second-moment matrix has condition numbers of 4.1e3 and 1.9e3, so
        its slowest direction needs about 3,900 s at lr 0.3 (decorrelated, the -whiten entry holds)
      expect.fast_share_j2.known: *slow-delta
      expect.fast_share_j3.known: *slow-delta
      expect.moves_share_j1.known: *slow-delta
      expect.moves_share_j3.known: *slow-delta
      expect.weight_err_max_pct.known: *slow-delta
  #    ... and with the subsystems decorrelated as well (scale: whiten), same claims
  - config: configs/feedback-error-exciting.yaml
    name: feedback-error-exciting-whiten
    set: {method.scale: whiten}
  # -- decorrelated subsystems on the book's own pattern: does it transfer after all?
  - config: configs/feedback-error.yaml
    name: feedback-error-whiten
    set:
      method.scale: whiten
      expect:
        share_max: {le: 0.05}
        fast_share_max: {le: 0.02}
        moves_share_max: {le: 0.02}
        weight_err_max_pct: {le: 2.0}
  # -- an arm whose links have their centres of mass off their axes and products of inertia:
  #    table 8.1's terms no longer suffice, and basis: auto picks the general table (34 terms
  #    for joint 1, 30 for joints 2-3); decorrelated subsystems on the exciting pattern, frozen
  #    shares on the novel trajectories against the same 2% bar
  - config: configs/feedback-error-exciting.yaml
    name: feedback-error-general-arm
    set:
      method.scale: whiten
      plant.links:
        - {m: 5.0, r: [0.02, -0.25, 0.01], I: [0.11, 0.012, 0.105, 0.002, 0.001, -0.003], B: 0.1}
        - {m: 3.0, r: [-0.25, 0.03, 0.02], I: [0.004, 0.065, 0.066, 0.003, 0.001, 0.002], B: 0.1}
        - {m: 2.0, r: [-0.22, -0.02, 0.015], I: [0.003, 0.043, 0.044, -0.002, 0.001, 0.001], B: 0.1}
      expect:
        fast_share_max: {le: 0.02}
        moves_share_max: {le: 0.02}
  # -- a payload of 20% of the forearm's mass grabbed after 10 minutes: the online share is back
  #    below 5% on every joint within 60 simulated seconds
  - config: configs/feedback-error.yaml
    name: feedback-error-payload
    set:
      budget.trials: 900
      perturb: [{kind: payload, at: 600, forearm_fraction: 0.2}]
      expect: {payload_recover_s: {le: 60}, payload_recovered: {ge: 1}}
  # -- a rate too large for the excitation: detected and reported as diverged, with the rate
  - config: configs/feedback-error.yaml
    name: feedback-error-diverge
    set: {method.lr: 30.0, budget.trials: 60, expect: {}, expect_status: diverged}
  # -- how much the chosen basis matters: random cosine features of the desired state in place
  #    of table 8.1, on the exciting pattern; their frozen model error on the fast pattern is
  #    claimed at least 10x the table's
  - config: configs/feedback-error-exciting.yaml
    name: feedback-error-random-features
    set:
      method.basis: random-features
      method.features: 300
      method.lr: 0.03
      expect:
        fast_model_err_pct: {ge: {of: feedback-error-exciting-whiten, times: 10}}
  # -- the classical baselines on the same arm and pattern: computed-torque control with the
  #    exact model, with every parameter 20% off, and the model's feedforward with the PD loop
  #    With the exact model the feedforward is the whole torque (Craig 1989, ch. 10): the
  #    feedback share is nearly nothing; with every parameter 20% off it stays above the 5% the
  #    book asks of feedback-error learning (ch. 8 introduction: the model-based approach needs
  #    an exact model)
  - config: configs/computed-torque.yaml
    set: {expect: {share_max: {le: 0.01}}}
  - config: configs/computed-torque.yaml
    name: computed-torque-20pct-off
    set: {method.model_error: 0.2, expect: {share_max: {gt: 0.05}}}
  - config: configs/computed-torque.yaml
    name: computed-torque-feedforward-20pct-off
    set: {method.model_error: 0.2, method.form: feedforward, expect: {share_max: {gt: 0.05}}}

  # Mobile robots: Hopfield recall of sonar room maps (section 8.3.1; Jorgensen 1987). Five
  # correlated rooms (configs/hopfield-map.yaml), one 45-beam door scan, 600 trials, over 10 seeds
  # of room sets (the rooms come from the run's seed). Rates by their mean over the sets with its
  # 95% bound (a minimum over three sets is set by one pair of rooms alike from the door); a
  # claim against another entry is paired by seed.
  # -- the book's "results ... not very encouraging": Hebbian storage of correlated rooms fails;
  #    none of them is even a fixed point of the unclamped network
  - config: configs/hopfield-map.yaml
    name: hopfield-map-hebb
    set:
      method.rule: hebb
      seeds: 10
      expect:
        identification_rate:
          le: 0.5
          over: mean
          known: >-
            over 10 room sets the rate's logit mean is 0.38, but the sets spread from 0.19 to 0.68
            (on some the mixture Hebbian recall ends in lies nearer the room entered most), so its
            95% bound is 0.50: not yet shown below 0.5, though no stored map is a fixed point on
            any set
        stored_fixed_point_fraction: {le: 0.0, over: max}
  # -- the pseudo-inverse rule stores them all; recall identifies the room and the recalled map
  #    is good enough to plan on
  - config: configs/hopfield-map.yaml
    set:
      seeds: 10
      expect:
        identification_rate: {ge: 0.85, over: mean}
        plan_success_rate: {ge: 0.90, over: mean}
  - config: configs/hopfield-map.yaml
    name: hopfield-map-12
    set:
      plant.count: 12
      seeds: 10
      expect:
        identification_rate:
          ge: 0.80
          over: mean
          known: >-
            over 10 sets of twelve rooms the logit mean is 0.75 (0.62 to 0.89 by set): with
            twelve correlated rooms in 1,024 units some pairs look alike from the door, and
            recall settles on the wrong one of the pair in most of their trials
  # -- a nearest-stored-map matcher (K N values, not N^2 weights) does at least as well, and the
  #    dense network is within 2 points of it
  - config: configs/hopfield-map.yaml
    name: nearest-map
    set:
      method: {kind: nearest-map}
      seeds: 10
      expect: {identification_rate: {ge: 0.93, over: mean}}
  - config: configs/hopfield-map.yaml
    name: nearest-map-12
    set:
      method: {kind: nearest-map}
      plant.count: 12
      seeds: 10
      expect:
        identification_rate:
          ge: 0.93
          over: mean
  - config: configs/hopfield-map.yaml
    name: hopfield-map-dense
    set:
      method: {kind: hopfield-map, rule: dense, beta: 0.1}
      seeds: 10
      expect: {identification_rate: {ge: {of: nearest-map, plus: -0.02}, over: mean}}
  # -- what the memory adds: planning on the scan alone is at least 10 points worse, paired by seed;
  #    planning on the true room's stored map (told the room) is the ceiling
  - config: configs/hopfield-map.yaml
    name: scan-only-free
    set:
      method: {kind: scan-only, unknown: free}
      seeds: 10
      expect: {plan_success_rate: {le: {of: hopfield-map, plus: -0.10}, over: mean}}
  - config: configs/hopfield-map.yaml
    name: scan-only-occupied
    set:
      method: {kind: scan-only, unknown: occupied}
      seeds: 10
      expect: {plan_success_rate: {le: {of: hopfield-map, plus: -0.10}, over: mean}}
  - config: configs/hopfield-map.yaml
    name: stored-map
    set:
      method: {kind: stored-map}
      seeds: 10
      expect: {plan_success_rate: {ge: {of: hopfield-map}, over: mean}}
  # -- anticipatory planning, the chapter's third way: follow, rescan every 5 cells, recall,
  #    re-plan; it succeeds at least as often as the one-scan plan (A* for speed: the comparison
  #    is within the run)
  - config: configs/hopfield-map.yaml
    name: hopfield-map-anticipatory
    set:
      method.anticipatory: true
      method.planner: a-star
      seeds: 10
      expect: {anticipatory_success_rate: {ge: {metric: plan_success_rate}, over: mean}}
  # -- the planners on the true rooms: the distance transform is the grid optimum on every
  #    problem; the potential field ends in a local minimum on a quarter of the door starts or
  #    more; annealing needs more than 1000 settling trials to match the distance transform
  - config: configs/path-planning.yaml
    set:
      seeds: 3
      expect:
        dt_success_rate: {ge: 1.0, over: min}
        dt_optimal_fraction: {ge: 1.0, over: min}
        pf_local_minimum_rate: {ge: 0.25, over: min}
        sa_settle_10_median: {gt: 1000, over: min}

  # Road following: ALVINN (section 8.3.2, figure 8.9; Pomerleau 1989). configs/alvinn.yaml: the
  # 1217-29-46 network trained on 1,200 perturbed views x 40 epochs from ten wooded roads of the
  # world the seed draws, judged open loop on 1,200 views of five held-out roads and closed loop
  # on the same five roads (10 km per seed, 30 km over the 3 seeds). Rates by their mean over the
  # seeds (the seeds drive equal distances, so the mean of interventions per km is the 30 km's);
  # a claim against another entry compares the means. The speed and lighting grids are a sweep
  # (configs/alvinn-sweep.yaml), not entries.
  # -- at 8 m/s: open-loop accuracy, autonomy, lateral offset
  - config: configs/alvinn.yaml
    name: alvinn-8
    set:
      seeds: 3
      expect:
        within_2_units: {ge: 0.75, over: mean}
        autonomy: {ge: 0.95, over: mean}
        offset_mean_m: {le: 0.15, over: mean}
        interventions_per_km: {le: {of: road-follower-8, times: 0.1}, over: mean}
  # -- at 5 m/s
  - config: configs/alvinn.yaml
    name: alvinn-5
    set:
      plant.speed: 5.0
      seeds: 3
      expect:
        autonomy: {ge: 0.98, over: mean}
  # -- the non-neural road follower on the same retinas and roads, and the oracle (the ceiling)
  - config: configs/alvinn.yaml
    name: road-follower-8
    set:
      method: {kind: road-follower}
      seeds: 3
  - config: configs/alvinn.yaml
    name: pure-pursuit-oracle-8
    set:
      method: {kind: pure-pursuit-oracle}
      seeds: 3
      expect:
        interventions_per_km: {le: 0.0, over: max}
  # -- behaviour cloning's classic failure: trained on a perfect driver's centred views alone,
  #    the network has at least 5x the interventions of the perturbed-view network
  - config: configs/alvinn.yaml
    name: alvinn-centred-8
    set:
      method: {kind: alvinn, views: centred}
      seeds: 3
      expect:
        interventions_per_km: {ge: {of: alvinn-8, times: 5}, over: mean}
  # -- open loop only: tree-free roads (no trunks, no shadows in view); the laser's controls
  #    (camera + laser no worse than camera alone by more than a point; its contribution is the
  #    difference from the shuffled-laser control); mirror augmentation as its own entry
  - config: configs/alvinn.yaml
    name: alvinn-tree-free
    set:
      method: {kind: alvinn, closed_loop: false}
      plant.trees_per_km: 0
      # 5 seeds: over the first 3 its 95% bound was 0.837, and their spread said about 5 would
      # resolve it (chosen once, before rerunning)
      seeds: 5
      expect:
        within_2_units: {ge: 0.85, over: mean}
  - config: configs/alvinn.yaml
    name: alvinn-camera-only
    set:
      method: {kind: alvinn, closed_loop: false, laser: "off"}
      seeds: 3
      expect:
        within_2_units: {le: {of: alvinn-8, plus: 0.01}, over: mean}
  - config: configs/alvinn.yaml
    name: alvinn-laser-shuffled
    set:
      method: {kind: alvinn, closed_loop: false, laser: shuffled}
      seeds: 3
  - config: configs/alvinn.yaml
    name: alvinn-mirror
    set:
      method: {kind: alvinn, closed_loop: false, mirror: true}
      seeds: 3
  # -- sensitivity to the training distribution (open loop, reported): views taken along each
  #    road in turn and presented in that order; bends under-represented; lighter and darker
  #    roads balanced; each view with its training road's own look instead of one of its own
  - config: configs/alvinn.yaml
    name: alvinn-sequential
    set:
      method: {kind: alvinn, closed_loop: false, order: sequential}
      seeds: 3
  - config: configs/alvinn.yaml
    name: alvinn-rare-curves
    set:
      method: {kind: alvinn, closed_loop: false, curves: rare}
      seeds: 3
  - config: configs/alvinn.yaml
    name: alvinn-balanced-polarity
    set:
      method: {kind: alvinn, closed_loop: false, polarity: balanced}
      seeds: 3
  - config: configs/alvinn.yaml
    name: alvinn-road-looks
    set:
      method: {kind: alvinn, closed_loop: false, looks: road}
      seeds: 3

  # The rubber-muscle arm: when does learning beat a model? (section 8.2's closing remark;
  # Hesselroth, Sarkar, van der Smagt & Schulten 1994). The map learns pressures over the two
  # cameras' view (soft-arm-som.yaml); the nominal controller triangulates, solves the IK and
  # inverts the frictionless static muscle model at the nominal temperature. 500 targets, each
  # reach from where the last left the arm; 3 seeds, claims on the mean of per-seed comparisons.
  # -- the map with a 1-degree loop through a +10 degrees C drift, the nominal controller beside it
  #    on the same arm warm from its first reach, alone and with its one corrective move (reported)
  - config: configs/soft-arm-som.yaml
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-1deg-warm
    set: {method.correction: false, perturb: [{kind: temperature, at: 0, delta_c: 10}]}
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-1deg-warm-corrected
    set: {perturb: [{kind: temperature, at: 0, delta_c: 10}]}
  # -- no friction, exact model: a perfect model wins, said plainly
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-exact
    set:
      plant.friction: 0.0
      method.correction: false
      seeds: 3
      expect:
        pos_err_mean_mm: {lt: {of: soft-arm-som-exact}, over: mean}
  # (soft-arm-som.yaml's map without its drift: 22,000 trials)
  - config: configs/soft-arm-som.yaml
    name: soft-arm-som-exact
    set:
      <<: &static-map {perturb: [], budget.trials: 22000, method.eval_every: 220}
      plant.friction: 0.0
      seeds: 3
  # -- a 1-degree hysteresis loop, or a datasheet error (braid angle +0.5 degrees): the map
  #    positions at least as well as the nominal controller
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-1deg
    set: {method.correction: false, seeds: 3}
  - config: configs/soft-arm-som.yaml
    name: soft-arm-som-1deg
    set:
      <<: *static-map
      seeds: 3
      expect:
        pos_err_mean_mm: {le: {of: soft-arm-nominal-1deg}, over: mean}
        # -- one extra corrective move (eq. 8.7 again) cuts the map's error at least 3x
        pos_err_pct_L:
          ge: {metric: extra_move_err_pct_L, times: 3}
          over: mean
          known: >-
            the extra move cuts the map's error 2.1-2.5x at a 1-degree loop, not 3x: measured
            with the map's own gross-then-fine procedure the first move is already better (it
            has learned its procedure's hysteresis), and the small correction that reverses it
            stays inside the friction dead band
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-braid
    set:
      plant.friction: 0.0
      plant.nominal: {braid_deg: 0.5}
      method.correction: false
      seeds: 3
      expect:
        pos_err_mean_mm: {ge: {of: soft-arm-som-exact}, over: mean}
  # -- no friction, +10 degrees C: the nominal controller's error grows at least 4x, while the
  #    map, learning on at its floor rates, is back within 1.5x of its error before the drift
  #    within 1,000 trials (a trial is a gross and a fine move: the drift at plant call 44,000)
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-warm
    set:
      plant.friction: 0.0
      method.correction: false
      perturb: [{kind: temperature, at: 0, delta_c: 10}]
      seeds: 3
      expect:
        pos_err_mean_mm: {ge: {of: soft-arm-nominal-exact, times: 4}, over: mean}
  - config: configs/soft-arm-som.yaml
    name: soft-arm-som-drift
    set:
      plant.friction: 0.0
      perturb: [{kind: temperature, at: 44000, delta_c: 10}]
      budget.trials: 25000
      method.eval_every: 100
      method.curve_targets: 200
      seeds: 3
      expect:
        recover_trials_within_1p5: {le: 1000, over: max}
        err_after_perturb_mm: {gt: {metric: err_before_perturb_mm, times: 1.5}, over: min}
  # -- the extra move at wider loops (2, 4, 8 degrees), reported; and the nominal controller's
  #    own correction at 4 degrees (it always undershoots from one side, so a second look helps)
  - config: configs/soft-arm-som.yaml
    name: soft-arm-som-2deg
    set: {<<: *static-map, plant.friction: 0.15}
  - config: configs/soft-arm-som.yaml
    name: soft-arm-som-4deg
    set: {<<: *static-map, plant.friction: 0.3}
  - config: configs/soft-arm-som.yaml
    name: soft-arm-som-8deg
    set: {<<: *static-map, plant.friction: 0.6}
  - config: configs/soft-arm-nominal.yaml
    name: soft-arm-nominal-4deg
    set: {plant.friction: 0.3}
  # -- feedback-error learning of a feed-forward pressure command, the elbow with a 4-degree
  #    loop and a 50 ms pressure lag, a 0.5 Hz swing, K_p 3 bar/rad: the feedback's share
  #    below 10% and the PD loop alone (the same method not learning: the same joint, start,
  #    periods and wear) at least 5x the tracking RMS error
  - config: configs/soft-arm-fel.yaml
    set:
      expect:
        share: {lt: 0.10}
        rms_err_deg: {le: {of: soft-arm-fel-pd, times: 0.2}}
  - config: configs/soft-arm-fel.yaml
    name: soft-arm-fel-pd
    set: {method.learn: false}
  # -- a 10x higher gain: the PD loop itself oscillates against the lag, worse than holding the
  #    joint still, and the run ends diverged, saying so (its metrics kept); reported: a 1 s period
  - config: configs/soft-arm-fel.yaml
    name: soft-arm-fel-kp30
    set: {method.kp: 30.0, expect_status: diverged}
  - config: configs/soft-arm-fel.yaml
    name: soft-arm-fel-kp30-pd
    set: {method.kp: 30.0, method.learn: false, expect_status: diverged}
  - config: configs/soft-arm-fel.yaml
    name: soft-arm-fel-1s
    set: {method.period_s: 1.0}
  - config: configs/soft-arm-fel.yaml
    name: soft-arm-fel-1s-pd
    set: {method.period_s: 1.0, method.learn: false}
