follower: pid-gap-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: default
params: {}
val_score: 0.9681393651070477
default_val_score: 0.9681393651070477
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.9681393651070477
  val_episodes: 54
  val_success: 1.0
- setting: trial 16
  params:
    tracker:
      accel_noise_mps2: 0.8364340423305494
      gate_chi2: 15.651087143828118
      lost_after_s: 0.6876131271054396
    lost_target:
      forecast_s: 1.9149850157429433
    speed_gain_rc_per_mps: 13.809855575020816
    kp_rc_per_m: 49.55533279403576
    ki_rc_per_m_s: 13.23343463791711
    kd_rc_s_per_m: 40.95006821569759
    bearing_gain_rc_per_rad: 68.70003341214127
    headway_s: 0.5269973872688469
    max_throttle_rc: 62.67759159234833
  train_score: 0.9723103320420374
  val_score: 0.8291166900316348
  val_episodes: 54
  val_success: 0.8703703703703703
- setting: trial 23
  params:
    tracker:
      accel_noise_mps2: 1.0681895257727623
      gate_chi2: 11.477754832553009
      lost_after_s: 0.6372749077913016
    lost_target:
      forecast_s: 1.4500998969048036
    speed_gain_rc_per_mps: 8.294654915536416
    kp_rc_per_m: 72.20367825359473
    ki_rc_per_m_s: 9.06495036154313
    kd_rc_s_per_m: 40.89413153295254
    bearing_gain_rc_per_rad: 103.73541220900351
    headway_s: 0.522139155953611
    max_throttle_rc: 49.780794056048315
  train_score: 0.9701553355596024
  val_score: 0.9340490164555012
  val_episodes: 54
  val_success: 0.9629629629629629
- setting: trial 20
  params:
    tracker:
      accel_noise_mps2: 0.6355398916302112
      gate_chi2: 16.984785303820825
      lost_after_s: 1.1511382835817128
    lost_target:
      forecast_s: 2.0547979576336033
    speed_gain_rc_per_mps: 16.446657469039224
    kp_rc_per_m: 73.47546790032096
    ki_rc_per_m_s: 11.035377558082867
    kd_rc_s_per_m: 21.43688464609147
    bearing_gain_rc_per_rad: 83.95149948774971
    headway_s: 0.5638924392058863
    max_throttle_rc: 44.95481117996563
  train_score: 0.9688990026154141
  val_score: 0.9283985557219182
  val_episodes: 54
  val_success: 0.9629629629629629
