# Measured figures cannot drift (tests/test_docs_figures.py).  Every number with a unit or a %
# that a page below quotes is either
#   - generated into it from its source: a `<!-- generated from FILE: HEADING -->` block that
#     `python -m tools.sync_docs` rebuilds;
#   - checked: listed under `checked`, per page, with the file whose text must hold its numbers; or
#   - a design constant: listed under `constants`, with what it is (settings, the paper's facts,
#     targets, benchmark conditions; never a measurement).
# The model cards' sources are committed beside the other measurements: docs/dnn-v1/, docs/dnn-v2/
# and docs/detector-v1/ (evaluations, sweep specs with their reports), the network files' meta.
# A checked figure's source may be a data file (.json, .csv, a network file's meta): its
# numbers must then be values of that file as rounded on the page.
pages:
- README.md
- docs/benchmarks.md
- docs/car.md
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
- docs/verdicts.md
- followers/dnn/weights/MODEL_CARD.md
- followers/dnn/weights/MODEL_CARD-v2.md
- followers/dnn/weights/MODEL_CARD-v3.md
- followers/vision/weights/MODEL_CARD.md
- followers/vision/weights/MODEL_CARD-v2.md
constants:
  0.7 s: the TTC brake's fitting window for a person's velocity (followers/safety/ttc.py TTCSettings.history_s)
  0.45 m: the TTC brake's corridor half-width (TTCSettings)
  0.15 m: the TTC brake's margin for the throttle cut (TTCSettings.limit_margin_m)
  0.05 m: the TTC brake's margin for the emergency brake (TTCSettings.brake_margin_m)
  0.25 s: the TTC brake's reaction (0.15 s) plus the ESC's lag (0.1 s)
  0.9 m: within it, a person lost from view is kept by the TTC brake as a ghost (TTCSettings.near_m)
  0.2 m: how far beyond the throttle cut's distance a ghost blocks the throttle (TTCSettings.ghost_block_m)
  1 s: how long a ghost walks on at the person's velocity (TTCSettings.ghost_drift_s)
  50 Hz: the servo and ESC PWM frame rate (firmware/avr/main.c, Timer1)
  0.5 µs: the PWM's pulse-width step (Timer1 at 2 MHz)
  1500 µs: the firmware's default neutral pulses (FTL_STEER_NEUTRAL_US, FTL_THROTTLE_NEUTRAL_US)
  4 µs: the board's encoder clock step (Timer0's count, firmware/avr/main.c)
  5 s: ftl calibrate's longest ESC arming hold (onboard/calibration_wizard.py MAX_ARMING_S)
  1000–2000 µs: the pulses the board's calibration mode accepts (FTL_CAL_PULSE_MIN_US / MAX_US)
  150 µs: the calibration mode's throttle cap above neutral (FTL_CAL_THROTTLE_MAX_US)
  20 Hz: ftl teleop's heartbeat and teleop rate (onboard/teleop.py)
  0.15 s: how long a teleop key's command is held after its last event (onboard/teleop.py HOLD_S)
  512 MB: the run log's default free-disk floor for camera frames (onboard/log_queue.py MIN_FREE_BYTES)
  95%: the confidence level of every interval the reports print
  99%: expert-v3's target success on tune-v2, the built-in scenarios and examples/heldout (a target)
  1.92 m: the height of bystander appearance C (vehicle_model/pedestrian.py)
  1.55 m: the height of bystander appearance D
  1.72 m: the height of bystander appearance E
  1.25 m: the height of bystander appearance F
  512 frames: a people-protocol log's length (eval/learning/protocols.py PEOPLE_LOG_FRAMES)
  8 px: the width of one of detector v2's 16 strips of the 128 px frame (followers/vision/people_config.py)
  20 x: the weight of detector v2's descriptor term (followers/vision/people_net.py DESCRIPTOR_WEIGHT)
  0.12 rad: detector v2's same-person bearing bound in decoding (SAME_PERSON_BEARING_RAD, a setting)
  5%: detector v2's range-error target (an issue)
  2-5 cm: a look-alike's height change (vehicle_model/pedestrian.py LOOKALIKE_HEIGHT_STEP_M and its floor)
  0.05 m/s: the speed below which the car counts as stopped (vehicle_model/crowd.py)
  0.3 m: the multi-person tracker's hidden-depth margin (followers/leader_tracking.py)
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
  1.8 m/s: the fastest a procedural walk's leader walks (the suites' design)
  16 episodes: the train episodes of each tuning trial (ftl tune's budget)
  18 logs: the paper's regression log count
  46 logs: the paper protocol's log count at scale 1 (by construction)
  32 frames: the drive log's flush interval (a setting)
  5 frames: the RN's LSTM window (the paper)
  10 frames: the throttle moving average (the paper)
  1 s: the lost-target forecast time and the RN-search limit (settings)
  0.33 s: 5 frames at 15 Hz (derived)
  10 s: the sweep/emergency-stop timeout (the paper) and zenoh's lease
  90%: a target stated in an issue
  85%: dnn-hierarchy-v3's success target on test-v2 (an issue)
  2%: dnn-hierarchy-v3's target for the time on the wrong person (an issue)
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
  24 episodes: the demo's eight laps x 3 seeds (by construction)
  1x: the baseline of a ratio column
  1.8 m: the braking distance from 3 m/s at the ESC model's brake deceleration (derived)
  6 x: the stereo frame's channels (left and right RGB), a network input's shape
  64 x: the networks' input height in pixels (64 x 128), a shape
  5 x: the RN's window of 5 frames, a shape
  0.67 s: 10 frames at 15 Hz (derived)
  0.8 m/s: expert-v2's speed margin over the pedestrian (a setting)
  35%: the share of the brake expert-v2 plans its closing speed with (a setting)
  1.0 m: expert-v2's gap and the DNN's close-range hold distance (settings)
  3 s: dnn-hierarchy-v2's brake hold (a setting)
  99%: the MCN's and the detector's accuracy target (the paper; an issue)
  8%: the detector's range-error target (an issue)
  0.03 rad: the detector's bearing-error target (an issue)
  62-74%: the detector's calibration target (an issue)
  420 episodes: tune-v2/val's size (210 walks x seeds 10, 11; eval/specs/suites/tune-v2.yaml)
  8 episodes: ftl dagger's default validation (eval/specs/validation/, 4 walks x seeds 100, 101)
  74%: the upper end of the detector's calibration target (an issue)
  30%: the share of a person's body that must be seen for them to count as visible (vehicle_model.visibility.VISIBLE_FRACTION)
  0.3-3 m: how far from clutter the detector protocol places a fifth of its views (a setting)
  15%: the detector protocol's share of views without a pedestrian (a setting)
  0.01 rad: the simulated detector's bearing noise (vehicle_model/sensors.py)
  4 m: a range bin's edge of the detector evaluation (RANGE_BINS_M)
  6 m: a range bin's edge of the detector evaluation (RANGE_BINS_M)
  1 to 6 m: range bins' edges of the detector evaluation (RANGE_BINS_M)
  0.06 rad: how close to the view's edge a misjudged frame was counted as at a boundary (the analysis's bound)
  4 px: 0.06 rad at the detector's input resolution (derived)
  0.15 m: how close to the minimum depth a misjudged frame was counted as at a boundary (the analysis's bound)
  0.8 m: how close to the maximum depth a misjudged frame was counted as at a boundary (the analysis's bound)
  10 m: the simulated detector's maximum range (vehicle_model/sensors.py)
  8 frames: the board's sequence window (FTL_SEQ_WINDOW, firmware/ftl_car/ftl_protocol.h)
  0.3 s: telemetry older than this is a lost link (onboard/link.py STALE_S)
  120 ms: the AVR watchdog's timeout (WDTO_120MS, firmware/avr/main.c)
checked:
  docs/data.md:
    4 min: docs/tune-v2-data/record.md
    40 s: docs/tune-v2-data/record.md
  docs/benchmarks.md:
    5.97x: benchmarks/RESULTS.md
  docs/dnn.md:
    99.97%: docs/dnn-v1/evaluation/evaluation-mcn.json
    9.6%: docs/dnn-v1/evaluation/evaluation-rn.json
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
    99.97%: docs/detector-v1/laps/detector-eval.md
    0.9%: docs/detector-v1/laps/detector-eval.md
    0.0036 rad: docs/detector-v1/laps/detector-eval.md
    96.86%: docs/detector-v1/random-poses/detector-eval.md
    1.9%: docs/detector-v1/random-poses/detector-eval.md
    0.0068 rad: docs/detector-v1/random-poses/detector-eval.md
  followers/dnn/weights/MODEL_CARD.md:
    13,632 frames: followers/dnn/weights/mcn-compact.pt
    3,408 frames: docs/dnn-v1/evaluation/evaluation-mcn.json
    13,976 frames: docs/dnn-v1/evaluation/evaluation-mcn.json
    99.97%: docs/dnn-v1/evaluation/evaluation-mcn.json
    93.52%: docs/dnn-v1/evaluation/evaluation-mcn.json
    88.55%: docs/dnn-v1/evaluation/evaluation-mcn.json
    9.6%: docs/dnn-v1/evaluation/evaluation-rn.json
    2.4%: docs/dnn-v1/evaluation/evaluation-rn.json
    6.0%: docs/dnn-v1/evaluation/evaluation-rn.json
    2.2%: docs/dnn-v1/evaluation/evaluation-rn.json
    5.0%: docs/dnn-v1/evaluation/evaluation-rn.json
    2.3%: docs/dnn-v1/evaluation/evaluation-rn.json
    5.4%: docs/dnn-v1/evaluation/evaluation-rn.json
    7.2%: docs/dnn-v1/evaluation/evaluation-rn.json
    12 episodes: docs/dnn-v1/closed-loop/report.md
    8 ± 18%: docs/dnn-v1/closed-loop/report.md
    36 episodes: docs/demo/report.md
    83-100%: docs/demo/report.md
  followers/dnn/weights/MODEL_CARD-v2.md:
    23 ± 12%: docs/dnn-v2/supervisor-ablation.md
    71-73%: docs/dnn-v2/supervisor-ablation.md
    71 ± 13%: docs/dnn-v2/supervisor-ablation.md
    73 ± 13%: docs/dnn-v2/supervisor-ablation.md
    170 episodes: docs/dnn-v2/experts/report.md
    89 ± 5%: docs/dnn-v2/experts/report.md
    0%: docs/dnn-v2/experts/report.md
    8 episodes: docs/dnn-v2/dagger.csv
    38%: docs/dnn-v2/dagger.csv
    88%: docs/dnn-v2/dagger.csv
    62%: docs/dnn-v2/dagger.csv
    1.31 m: docs/dnn-v2/dagger.csv
    0.57 m: docs/dnn-v2/dagger.csv
    1.13 m: docs/dnn-v2/dagger.csv
    1.25 m: docs/dnn-v2/dagger.csv
    0.87 m: docs/dnn-v2/dagger.csv
    14.0%: docs/dnn-v2/dagger.csv
    11.2%: docs/dnn-v2/dagger.csv
    12.5%: docs/dnn-v2/dagger.csv
    12.4%: docs/dnn-v2/dagger.csv
    13.9%: docs/dnn-v2/dagger.csv
    3,408 frames: docs/dnn-v2/evaluation/evaluation-mcn.json
    13,976 frames: docs/dnn-v2/evaluation/evaluation-mcn.json
    100.00%: docs/dnn-v2/evaluation/evaluation-mcn.json
    99.99%: docs/dnn-v2/evaluation/evaluation-mcn.json
    377 frames: docs/dnn-v2/evaluation/evaluation-mcn.json
    99.47%: docs/dnn-v2/evaluation/evaluation-mcn.json
    98.53%: docs/dnn-v1/evaluation/evaluation-mcn-extended.json
    82.49%: docs/dnn-v1/evaluation/evaluation-mcn-extended.json
    10.9%: docs/dnn-v2/evaluation/evaluation-rn.json
    2.1-4.9%: docs/dnn-v2/evaluation/evaluation-rn.json
    3.1-10.9%: docs/dnn-v2/evaluation/evaluation-rn.json
    64 ± 16%: docs/dnn-v2/demo-report.md
    36 episodes: docs/dnn-v2/demo-report.md
    0 ± 0%: docs/dnn-v2/demo-report.md
    10.30 m: docs/dnn-v2/demo-report.md
    50 ± 33%: docs/heldout/report.md
    12 episodes: docs/heldout/report.md
    100 ± 0%: docs/heldout/report.md
  followers/dnn/weights/MODEL_CARD-v3.md:
    100%: docs/leaderboard/test-v2/leaderboard.md
    480 episodes: docs/leaderboard/test-v2/leaderboard.md
    96%: docs/leaderboard/test-v2/leaderboard.md
    78%: docs/leaderboard/test-v2/leaderboard.md
    6.8%: docs/leaderboard/test-v2/leaderboard.md
    346 episodes: docs/leaderboard/test-v2/leaderboard.md
    1.80 ± 0.52 s: docs/leaderboard/test-v2/leaderboard.md
    92%: docs/leaderboard/test-v2/leaderboard.md
    0.84 ± 0.17 m: docs/leaderboard/test-v2/leaderboard.md
    94%: docs/leaderboard/test-v2/leaderboard.md
    84%: docs/leaderboard/test-v2/leaderboard.md
    81%: docs/leaderboard/test-v2/leaderboard.md
    72%: docs/leaderboard/test-v2/leaderboard.md
    31%: docs/leaderboard/test-v2/leaderboard.md
    28%: docs/leaderboard/test-v2/leaderboard.md
    3%: docs/leaderboard/test-v2/leaderboard.md
    148 logs: docs/tune-v2-data/record-summary.md
    76,676 frames: docs/tune-v2-data/record-summary.md
    9%: docs/tune-v2-data/record-summary.md
    59,292 frames: docs/tune-v2-data/record-summary.md
    3.2 GB: docs/tune-v2-data/record.md
    4 min: docs/tune-v2-data/record.md
    40 s: docs/tune-v2-data/record.md
    10 min: docs/dnn-v3/wall-times.md
    76 min: docs/dnn-v3/wall-times.md
    48 min: docs/dnn-v3/wall-times.md
    11-13 min: docs/dnn-v3/wall-times.md
    24-38 min: docs/dnn-v3/wall-times.md
    76.9%: docs/dnn-v3/dagger-base/dagger.csv
    0.86 m: docs/dnn-v3/dagger-base/dagger.csv
    22.3%: docs/dnn-v3/dagger-base/dagger.csv
    78.3%: docs/dnn-v3/dagger-base/dagger.csv
    0.65 m: docs/dnn-v3/dagger-base/dagger.csv
    21.7%: docs/dnn-v3/dagger-base/dagger.csv
    75.7%: docs/dnn-v3/dagger-base/dagger.csv
    0.82 m: docs/dnn-v3/dagger-base/dagger.csv
    20.0%: docs/dnn-v3/dagger-base/dagger.csv
    71.4%: docs/dnn-v3/dagger-gated/dagger.csv
    1.14 m: docs/dnn-v3/dagger-gated/dagger.csv
    42.3%: docs/dnn-v3/dagger-gated/dagger.csv
    73.1%: docs/dnn-v3/dagger-gated/dagger.csv
    1.19 m: docs/dnn-v3/dagger-gated/dagger.csv
    39.6%: docs/dnn-v3/dagger-gated/dagger.csv
    51%: docs/leaderboard/tune-v2-val/leaderboard.md
    76%: docs/leaderboard/tune-v2-val/leaderboard.md
    0%: docs/dnn-v3/ablation-round-0.md
    32%: docs/dnn-v3/ablation-round-0.md
    21%: docs/dnn-v3/ablation-round-0.md
    36%: docs/dnn-v3/ablation-round-0.md
    46%: docs/dnn-v3/ablation-round-0.md
    64%: docs/dnn-v3/ablation-round-0.md
    89%: docs/dnn-v3/ablation-round-0.md
    82%: docs/dnn-v3/ablation-round-0.md
    28 episodes: docs/dnn-v3/ablation-round-0.md
    3,408 frames: docs/dnn-v3/evaluation/round-0-base/evaluation-mcn.json
    13,976 frames: docs/dnn-v3/evaluation/round-0-base/evaluation-mcn.json
    99.6%: docs/dnn-v3/evaluation/round-0-base/evaluation-mcn.json
    8.0-22.3%: docs/dnn-v3/evaluation/round-0-base/evaluation-rn.json
    6.4-14.4%: docs/dnn-v3/evaluation/round-0-base/evaluation-rn.json
    36 episodes: docs/demo/report.md
  followers/vision/weights/MODEL_CARD-v2.md:
    8 logs: docs/detector-v2/laps/people-eval.md
    61%: docs/detector-v2/record.md
    66%: docs/detector-v2/record.md
    56%: docs/detector-v2/record.md
    48%: docs/detector-v2/record.md
    87%: docs/detector-v2/record.md
    88%: docs/detector-v2/record.md
    3 min: docs/detector-v2/record.md
    27 s: docs/detector-v2/record.md
    29 s: docs/detector-v2/record.md
    38 min: docs/detector-v2/record.md
    32 s: docs/detector-v2/record.md
    128 logs: docs/detector-v2/record.md
    65,536 frames: docs/detector-v2/record.md
    32 logs: docs/detector-v2/record.md
    16,384 frames: docs/detector-v2/random-poses/people-eval.md
    1-2 m: docs/detector-v2/laps/people-eval.md
    78.45%: docs/detector-v2/random-poses/people-eval.md
    99.69%: docs/detector-v2/laps/people-eval.md
    4.4%: docs/detector-v2/random-poses/people-eval.md
    2.7%: docs/detector-v2/laps/people-eval.md
    64.0%: docs/detector-v2/random-poses/people-eval.md
    75.2%: docs/detector-v2/random-poses/people-eval.md
    60.5%: docs/detector-v2/laps/people-eval.md
    80.7%: docs/detector-v2/laps/people-eval.md
    58.3%: docs/detector-v2/random-poses/people-eval.md
    1,584 frames: docs/detector-v2/random-poses/people-eval.md
  followers/vision/weights/MODEL_CARD.md:
    82,516 frames: followers/vision/weights/detector-compact-v1.pt
    1-2 m: docs/detector-v1/laps/detector-eval.md
    16,000 frames: docs/detector-v1/random-poses/detector-eval.md
    1.9%: docs/detector-v1/random-poses/detector-eval.md
    0.0068 rad: docs/detector-v1/random-poses/detector-eval.md
    96.86%: docs/detector-v1/random-poses/detector-eval.md
    70.6%: docs/detector-v1/random-poses/detector-eval.md
    70.3%: docs/detector-v1/random-poses/detector-eval.md
    0.9%: docs/detector-v1/laps/detector-eval.md
    0.0036 rad: docs/detector-v1/laps/detector-eval.md
    99.97%: docs/detector-v1/laps/detector-eval.md
    78.9%: docs/detector-v1/laps/detector-eval.md
    71.1%: docs/detector-v1/laps/detector-eval.md
