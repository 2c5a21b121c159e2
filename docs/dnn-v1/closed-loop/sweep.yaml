# dnn-hierarchy-v1 in closed loop on six built-in walks, with the paper's 10-frame throttle
# average and without it (MODEL_CARD.md "Closed loop"; report.md beside it is its report).
#   ftl sweep docs/dnn-v1/closed-loop/sweep.yaml --out runs/dnn-v1-closed-loop --workers 2
#   ftl report runs/dnn-v1-closed-loop
name: dnn-v1-closed-loop
description: dnn-hierarchy-v1 with and without the 10-frame throttle average
followers:
  - dnn-hierarchy-v1
  - {id: dnn-hierarchy-v1, label: dnn-hierarchy-v1 throttle_window=1, params: {supervisor: {throttle_window: 1}}}
scenarios: [lap-ccw-12, lap-cw-6, random-walk, stop-and-go, lateral-exit, vanish]
seeds: [0, 1]
