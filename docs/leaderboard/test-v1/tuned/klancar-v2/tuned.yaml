follower: klancar-v2
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 11
params:
  people:
    appearance_weight: 0.8623135038078562
    descriptor_gate: 0.41295136346645017
    reid_distance: 0.07053988541462809
    delete_after_s: 1.6448214233603777
  crowd:
    hidden_keep_s: 4.153826190945917
    yield_margin_m: 0.391468437510878
  tracker:
    accel_noise_mps2: 1.613432119014255
    gate_chi2: 23.619103798209775
    lost_after_s: 2.452453711520989
  lost_target:
    forecast_s: 1.3384339866108181
  speed_gain_rc_per_mps: 24.60666085803898
  k_x: 1.764961418015348
  k_y: 3.905772053491214
  k_theta: 9.54492867667709
  window_s: 1.063322124925823
  min_gap_m: 0.7821894222373829
val_score: 0.8627911526290913
default_val_score: 0.46586749150395135
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.46586749150395135
  val_episodes: 54
  val_success: 0.6851851851851852
- setting: trial 11
  params:
    people:
      appearance_weight: 0.8623135038078562
      descriptor_gate: 0.41295136346645017
      reid_distance: 0.07053988541462809
      delete_after_s: 1.6448214233603777
    crowd:
      hidden_keep_s: 4.153826190945917
      yield_margin_m: 0.391468437510878
    tracker:
      accel_noise_mps2: 1.613432119014255
      gate_chi2: 23.619103798209775
      lost_after_s: 2.452453711520989
    lost_target:
      forecast_s: 1.3384339866108181
    speed_gain_rc_per_mps: 24.60666085803898
    k_x: 1.764961418015348
    k_y: 3.905772053491214
    k_theta: 9.54492867667709
    window_s: 1.063322124925823
    min_gap_m: 0.7821894222373829
  train_score: 0.9704858822470184
  val_score: 0.8627911526290913
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 7
  params:
    people:
      appearance_weight: 1.5431008390966792
      descriptor_gate: 0.28384662788481013
      reid_distance: 0.11115820376598103
      delete_after_s: 1.3705655002868586
    crowd:
      hidden_keep_s: 8.929928774000455
      yield_margin_m: 0.485954654476894
    tracker:
      accel_noise_mps2: 2.806688076625197
      gate_chi2: 14.230889460496766
      lost_after_s: 2.2581865555130296
    lost_target:
      forecast_s: 1.4029136402387452
    speed_gain_rc_per_mps: 38.46292721531284
    k_x: 1.5896066112599205
    k_y: 2.1137582004565045
    k_theta: 3.0754294236235573
    window_s: 1.076772793237334
    min_gap_m: 0.7809448900047296
  train_score: 0.9701484734702909
  val_score: 0.8418919282324671
  val_episodes: 54
  val_success: 0.8888888888888888
- setting: trial 19
  params:
    people:
      appearance_weight: 1.0823286656158722
      descriptor_gate: 0.26695135708051676
      reid_distance: 0.06455422852988071
      delete_after_s: 1.3076962702470525
    crowd:
      hidden_keep_s: 6.7341992327287254
      yield_margin_m: 0.2614096856543632
    tracker:
      accel_noise_mps2: 1.4819033199972758
      gate_chi2: 24.776686933534155
      lost_after_s: 1.8092317587486733
    lost_target:
      forecast_s: 1.127519961879447
    speed_gain_rc_per_mps: 24.747597712443575
    k_x: 1.687755409969348
    k_y: 9.787885223083855
    k_theta: 6.1663731731876865
    window_s: 1.113013709460974
    min_gap_m: 0.6921586579090083
  train_score: 0.9680424664835022
  val_score: 0.8370987915222283
  val_episodes: 54
  val_success: 0.8888888888888888
