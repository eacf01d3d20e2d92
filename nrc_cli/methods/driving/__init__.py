"""Road following (section 8.3.2; Pomerleau 1989): ALVINN's network, the non-neural follower
and the geometric oracle, on the road-vehicle plant."""
