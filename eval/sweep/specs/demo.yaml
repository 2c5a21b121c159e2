# The demo (`ftl demo`): every registered follower over the paper's eight lap
# scenarios plus random-walk, lateral-exit, stop-and-go and vanish, three seeds.
# A copy lives in examples/demo.yaml.
name: demo
description: every registered follower on the paper's laps and the harder walks
followers: all
scenarios: [lap-cw-12, lap-cw-3, lap-cw-6, lap-cw-9, lap-ccw-12, lap-ccw-3, lap-ccw-6, lap-ccw-9,
            random-walk, lateral-exit, stop-and-go, vanish]
seeds: [0, 1, 2]
