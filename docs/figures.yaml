# Measured figures cannot drift (tests/test_docs_figures.py).  Every number with a unit or a %
# that a page below quotes is either
#   - generated into it from its source: a `<!-- generated from FILE: HEADING -->` block that
#     `python -m tools.sync_docs` rebuilds;
#   - checked: listed under `checked`, per page, with the file whose text must hold its numbers; or
#   - a design constant: listed under `constants`, with what it is (settings, the paper's facts,
#     targets, benchmark conditions; never a measurement).
# Not covered yet: the model cards (followers/*/weights/MODEL_CARD*.md), whose figures come from
# training runs that are not committed.
pages:
- README.md
- docs/benchmarks.md
- docs/data.md
- docs/dnn.md
- docs/extending.md
- docs/followers.md
- docs/layout.md
- docs/mpc.md
- docs/onboard.md
- docs/paper-figures.md
- docs/perception.md
- docs/sweeps.md
constants:
  95%: the confidence level of every interval the reports print
  2 s: the MPCs' prediction horizon and ros_arduino_bridge's link timeout (design values)
  15 Hz: the control and camera rate (DESIGN.md)
  0.5 m: the assumed wheelbase
  0.5 rad: the assumed steering limit
  3 m/s: the assumed top speed, and a benchmark condition
  340 px: the assumed ZED focal length at 672x376
  0.12 m: the ZED's stereo baseline (the paper)
  0.35 m: the assumed camera mounting height
  0.15 rad: the assumed camera pitch
  0.25 rad: the wheel angle of the prediction-error benchmark (a condition)
  5x: a target of the batched-world benchmark
  18 logs: the paper's regression log count
  46 logs: the paper protocol's log count at scale 1 (by construction)
  32 frames: the drive log's flush interval (a setting)
  5 frames: the RN's LSTM window (the paper)
  10 frames: the throttle moving average (the paper)
  1 s: the lost-target forecast time and the RN-search limit (settings)
  0.33 s: 5 frames at 15 Hz (derived)
  10 s: the sweep/emergency-stop timeout (the paper) and zenoh's lease
  90%: a target stated in an issue
  75%: a target stated in an issue
  60%: a target (issue) and the loop's act budget (setting)
  3 m: the laps' circle radius (scenario design)
  80%: the success definition's in-view share
  1 m: the success definition's gap error bound and pid-gap-v1's gap (design)
  0.25 m: the success definition's gap tolerance
  1.5 m: the default target gap (setting)
  2 m/s: a speed condition (benchmark and odometry-noise bound)
  1 m/s: a speed condition of the prediction-error benchmark
  4 m/s: a speed condition of the prediction-error benchmark
  1%: mpc-v2's RTI threshold (setting)
  25 ms: mpc-st-v1's RK4 sub-step (setting)
  1.5x: a pedestrian-speed condition of the MPC benchmark
  30 s: the onboard example's drive length (a command's argument)
  0.2 s: the mux's per-input timeout (setting)
  0.5 s: the deadman's timeout (setting)
  250 ms: the firmware's link failsafe (design)
  20%: the paper's RMSE bar
  1-4 m: the range bin the detector's targets are quoted at
  0.5-9.5 m: the detector protocol's range of poses (design)
  120 episodes: 12 scenarios x 10 seeds (the benchmark's size, by construction)
  1x: the baseline of a ratio column
  1.8 m: the braking distance from 3 m/s at the ESC model's brake deceleration (derived)
checked:
  docs/benchmarks.md:
    5.97x: benchmarks/RESULTS.md
  docs/dnn.md:
    99.97%: followers/dnn/weights/MODEL_CARD.md
    9.6%: followers/dnn/weights/MODEL_CARD.md
    5.97x: benchmarks/RESULTS.md
  docs/layout.md:
    0.38 ms: benchmarks/RESULTS.md
  docs/mpc.md:
    0.2x: benchmarks/RESULTS.md
    0.4x: benchmarks/RESULTS.md
    0.3x: benchmarks/RESULTS.md
    1.2x: benchmarks/RESULTS.md
    3.0x: benchmarks/RESULTS.md
    6.0x: benchmarks/RESULTS.md
    81.7%: benchmarks/RESULTS.md
    0.648 m: benchmarks/RESULTS.md
    82.5%: benchmarks/RESULTS.md
    0.581 m: benchmarks/RESULTS.md
    1.03 ms: benchmarks/RESULTS.md
    2.16 ms: benchmarks/RESULTS.md
    76.7%: benchmarks/RESULTS.md
    0.733 m: benchmarks/RESULTS.md
    82.5-83.3%: benchmarks/RESULTS.md
    0.555-0.587 m: benchmarks/RESULTS.md
    0.048 m: benchmarks/RESULTS.md
    0.313 m: benchmarks/RESULTS.md
    0.906 m: benchmarks/RESULTS.md
    1.727 m: benchmarks/RESULTS.md
    0.625 m: benchmarks/RESULTS.md
    70%: benchmarks/RESULTS.md
    4.42 m: benchmarks/RESULTS.md
    3.62 m: benchmarks/RESULTS.md
    1.381 m: benchmarks/RESULTS.md
    32.5%: benchmarks/RESULTS.md
    31.7%: benchmarks/RESULTS.md
  docs/perception.md:
    99.97%: followers/vision/weights/MODEL_CARD.md
    0.9%: followers/vision/weights/MODEL_CARD.md
    0.0036 rad: followers/vision/weights/MODEL_CARD.md
    96.86%: followers/vision/weights/MODEL_CARD.md
    1.9%: followers/vision/weights/MODEL_CARD.md
    0.0068 rad: followers/vision/weights/MODEL_CARD.md
