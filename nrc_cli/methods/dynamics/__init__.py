"""Dynamics (section 8.2): make the arm follow a trajectory. The PD loop, computed torque and
feedback-error learning of Kawato et al., with ``tracking_base`` their shared loop and report."""
