# The demonstrators on every built-in scenario, seeds 0-9 (MODEL_CARD-v2.md item 1;
# report.md beside it is its report).
#   ftl sweep docs/dnn-v2/experts/sweep.yaml --out runs/experts --workers 2 && ftl report runs/experts
name: experts
description: expert-v1 and expert-v2 on every built-in scenario
followers: [expert-v1, expert-v2]
scenarios: [lap-cw-12, lap-cw-3, lap-cw-6, lap-cw-9, lap-ccw-12, lap-ccw-3, lap-ccw-6, lap-ccw-9, stand-12, stand-3,
            stand-6, stand-9, empty, random-walk, lateral-exit, stop-and-go, vanish]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
