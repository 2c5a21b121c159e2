# A small comparison grid: two classical followers, two scenarios, two seeds,
# two detector dropout rates = 16 episodes, about a minute on two workers.
#   ftl sweep examples/sweep-small.yaml --out runs/sweep-small --workers 2
#   ftl report runs/sweep-small
name: sweep-small
description: pursuit vs. PID gap keeping under detector dropouts
followers:
  - pursuit-kf-v1
  - id: pid-gap-v1
    label: pid-gap-1.0m
scenarios: [lap-ccw-12, stop-and-go]
seeds: [0, 1]
conditions:
  dropout_rate: [0.05, 0.3]
