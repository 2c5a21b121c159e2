# Held-out walk: never trained on, never used to select a model or a setting; run only to report (README, model card).
name: heldout-slalom
version: 1
description: "a slalom ahead, 1.5 m either side, a 6 m period, 30 m long"
duration_s: 40.0
pedestrian: B
walk:
  start: [2.50, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [3.00, 0.75], speed: 1.20}
    - {to: [3.50, 1.30], speed: 1.20}
    - {to: [4.00, 1.50], speed: 1.20}
    - {to: [4.50, 1.30], speed: 1.20}
    - {to: [5.00, 0.75], speed: 1.20}
    - {to: [5.50, 0.00], speed: 1.20}
    - {to: [6.00, -0.75], speed: 1.20}
    - {to: [6.50, -1.30], speed: 1.20}
    - {to: [7.00, -1.50], speed: 1.20}
    - {to: [7.50, -1.30], speed: 1.20}
    - {to: [8.00, -0.75], speed: 1.20}
    - {to: [8.50, -0.00], speed: 1.20}
    - {to: [9.00, 0.75], speed: 1.20}
    - {to: [9.50, 1.30], speed: 1.20}
    - {to: [10.00, 1.50], speed: 1.20}
    - {to: [10.50, 1.30], speed: 1.20}
    - {to: [11.00, 0.75], speed: 1.20}
    - {to: [11.50, 0.00], speed: 1.20}
    - {to: [12.00, -0.75], speed: 1.20}
    - {to: [12.50, -1.30], speed: 1.20}
    - {to: [13.00, -1.50], speed: 1.20}
    - {to: [13.50, -1.30], speed: 1.20}
    - {to: [14.00, -0.75], speed: 1.20}
    - {to: [14.50, -0.00], speed: 1.20}
    - {to: [15.00, 0.75], speed: 1.20}
    - {to: [15.50, 1.30], speed: 1.20}
    - {to: [16.00, 1.50], speed: 1.20}
    - {to: [16.50, 1.30], speed: 1.20}
    - {to: [17.00, 0.75], speed: 1.20}
    - {to: [17.50, 0.00], speed: 1.20}
    - {to: [18.00, -0.75], speed: 1.20}
    - {to: [18.50, -1.30], speed: 1.20}
    - {to: [19.00, -1.50], speed: 1.20}
    - {to: [19.50, -1.30], speed: 1.20}
    - {to: [20.00, -0.75], speed: 1.20}
    - {to: [20.50, -0.00], speed: 1.20}
    - {to: [21.00, 0.75], speed: 1.20}
    - {to: [21.50, 1.30], speed: 1.20}
    - {to: [22.00, 1.50], speed: 1.20}
    - {to: [22.50, 1.30], speed: 1.20}
    - {to: [23.00, 0.75], speed: 1.20}
    - {to: [23.50, 0.00], speed: 1.20}
    - {to: [24.00, -0.75], speed: 1.20}
    - {to: [24.50, -1.30], speed: 1.20}
    - {to: [25.00, -1.50], speed: 1.20}
    - {to: [25.50, -1.30], speed: 1.20}
    - {to: [26.00, -0.75], speed: 1.20}
    - {to: [26.50, -0.00], speed: 1.20}
    - {to: [27.00, 0.75], speed: 1.20}
    - {to: [27.50, 1.30], speed: 1.20}
    - {to: [28.00, 1.50], speed: 1.20}
    - {to: [28.50, 1.30], speed: 1.20}
    - {to: [29.00, 0.75], speed: 1.20}
    - {to: [29.50, 0.00], speed: 1.20}
    - {to: [30.00, -0.75], speed: 1.20}
    - {to: [30.50, -1.30], speed: 1.20}
    - {to: [31.00, -1.50], speed: 1.20}
    - {to: [31.50, -1.30], speed: 1.20}
    - {to: [32.00, -0.75], speed: 1.20}
    - {to: [32.50, -0.00], speed: 1.20}
