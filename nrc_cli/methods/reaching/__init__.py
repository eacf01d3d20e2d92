"""Kinematic reaching (section 8.1): put the hand on a target. The inverse-kinematics baselines,
the feed-forward controllers of Psaltis et al. (``ffn_base`` their shared loop), the eye-in-hand
controllers of van der Smagt & Kröse (``eye_in_hand_base`` their trial protocol) and the
topology-conserving map of Ritter, Martinetz & Schulten."""
