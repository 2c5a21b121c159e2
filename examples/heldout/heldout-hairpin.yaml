# Held-out walk: never trained on, never used to select a model or a setting; run only to report (README, model card).
name: heldout-hairpin
version: 1
description: walks 6.5 m ahead, a hairpin of 2 m radius to the left, walks back 5 m and stands
duration_s: 40.0
pedestrian: B
walk:
  start: [2.50, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [9.00, 0.00], speed: 1.20}
    - {to: [9.77, 0.15], speed: 1.00}
    - {to: [10.41, 0.59], speed: 1.00}
    - {to: [10.85, 1.23], speed: 1.00}
    - {to: [11.00, 2.00], speed: 1.00}
    - {to: [10.85, 2.77], speed: 1.00}
    - {to: [10.41, 3.41], speed: 1.00}
    - {to: [9.77, 3.85], speed: 1.00}
    - {to: [9.00, 4.00], speed: 1.00}
    - {to: [4.00, 4.00], speed: 1.10}
