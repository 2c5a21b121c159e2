"""A template follower plugin: ``creep-v1`` (:mod:`ftl_creep.follower`)."""
