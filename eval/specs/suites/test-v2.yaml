name: test
version: 2
kind: test
description: held out, for reporting once, with other people in the scene and ray-cast
  occlusion on; generation and episode seeds in the reserved range, none of test-v1's
splits:
  test:
    walks:
      families:
      - curve
      - speed-profile
      - step-back
      - lateral-exit
      - spiral
      - u-turn
      - start-offset
      - sensing
      - clutter
      - crossing
      - alongside
      - overtaking
      - standing
      - fork
      - clutter-bare
      per_family: 16
      first_seed: 1100000
      occlusion: true
    seeds:
    - 1100000
    - 1100001
    digest: 51a33cc553eacff9d9af9bd48ffdbb9e1193c30f20646ed576b6e6a3578b63db
