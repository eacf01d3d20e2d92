# The nrc suite: every claim of the chapter that nrc reproduces, runnable in one command:
#   nrc run experiments.yaml
# Each entry names an experiment file in configs/ (optionally renamed and overridden with
# `set:`), or is an experiment written inline.
suite: nrc
description: Reproductions of Kröse & van der Smagt, ch. 8 "Robot Control", and the papers it cites.
experiments:
  # Analytic baselines (chapter introduction; section 8.1, eq. 8.2)
  - config: configs/analytic-ik-arm3-stereo.yaml
  - config: configs/analytic-ik-arm3-noisy-stereo.yaml
  - config: configs/analytic-ik-planar.yaml
  - config: configs/dls-ik-arm3.yaml
  - config: configs/dls-ik-planar3.yaml
