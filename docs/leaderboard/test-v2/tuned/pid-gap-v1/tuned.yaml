follower: pid-gap-v1
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: default
params: {}
val_score: 0.6662271209670734
default_val_score: 0.6662271209670734
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.6662271209670734
  val_episodes: 420
  val_success: 0.7476190476190476
- setting: trial 23
  params:
    tracker:
      accel_noise_mps2: 0.798962686314641
      gate_chi2: 16.717207477515334
      lost_after_s: 2.983562020667024
    lost_target:
      forecast_s: 1.5809350364077914
    speed_gain_rc_per_mps: 10.72536877039399
    kp_rc_per_m: 53.72212441234867
    ki_rc_per_m_s: 8.115657134157004
    kd_rc_s_per_m: 49.443679156202066
    bearing_gain_rc_per_rad: 56.33812594047094
    headway_s: 0.9262232427896759
    max_throttle_rc: 31.184969164506796
  train_score: 0.6079134299119076
  val_score: 0.6085415805447002
  val_episodes: 420
  val_success: 0.669047619047619
- setting: trial 17
  params:
    tracker:
      accel_noise_mps2: 0.8994459429684584
      gate_chi2: 14.525092148856551
      lost_after_s: 2.6277983015689643
    lost_target:
      forecast_s: 2.489038101821167
    speed_gain_rc_per_mps: 12.137337194885767
    kp_rc_per_m: 51.44168303334239
    ki_rc_per_m_s: 8.656627333104911
    kd_rc_s_per_m: 63.52750195229827
    bearing_gain_rc_per_rad: 50.015643659742615
    headway_s: 0.7380130267652751
    max_throttle_rc: 67.14519576297549
  train_score: 0.5724600377985645
  val_score: 0.5462225363684499
  val_episodes: 420
  val_success: 0.5952380952380952
- setting: trial 22
  params:
    tracker:
      accel_noise_mps2: 0.7467176950678491
      gate_chi2: 18.092408766879895
      lost_after_s: 2.6311421237606933
    lost_target:
      forecast_s: 1.897728905139532
    speed_gain_rc_per_mps: 9.295370239175169
    kp_rc_per_m: 59.317211636737206
    ki_rc_per_m_s: 11.7669778249784
    kd_rc_s_per_m: 57.34792551352069
    bearing_gain_rc_per_rad: 41.162097967486716
    headway_s: 0.7424058977115453
    max_throttle_rc: 49.723443437612204
  train_score: 0.5718118203688427
  val_score: 0.5005878914798245
  val_episodes: 420
  val_success: 0.5523809523809524
