# The demo (`ftl demo`): the newest version of every follower family over the paper's eight lap
# scenarios plus random-walk, lateral-exit, stop-and-go and vanish, three seeds.
# A copy lives in examples/demo.yaml.
name: demo
description: the newest version of every follower family on the paper's laps and the harder walks
followers: newest   # older versions stay registered, and in the leaderboard
scenarios: [lap-cw-12, lap-cw-3, lap-cw-6, lap-cw-9, lap-ccw-12, lap-ccw-3, lap-ccw-6, lap-ccw-9,
            random-walk, lateral-exit, stop-and-go, vanish]
seeds: [0, 1, 2]
