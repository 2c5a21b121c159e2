name: test
version: 1
kind: test
description: held out, for reporting once; generation and episode seeds in the reserved
  range
splits:
  test:
    walks:
      per_family: 23
      first_seed: 1000000
    seeds:
    - 1000000
    - 1000001
    digest: ad5124e0249e4493868e3a0b3a2d92a182be2c0cda79cb03b82f280273597360
