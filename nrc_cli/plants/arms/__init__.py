"""The arms (sections 8.1 and 8.2): the planar arm and arm3 with their closed-form kinematics,
arm3 as a dynamical system, and the pneumatic rubber-muscle arm; the workcell each is built
into (the arm as it really is, its sensor, its targets, its wear), and the spec sections they
share (``configs``: workspaces, wear and tear)."""
