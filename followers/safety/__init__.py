"""Follower-independent safety filters that sit after a follower and before the mux (``followers.safety.ttc``)."""
