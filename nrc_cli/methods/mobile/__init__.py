"""The mobile robots (section 8.3): room maps recalled by a Hopfield network and the planners
they feed."""
