follower: pid-gap-v2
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
val_score: 0.9698303265074574
default_val_score: 0.9698303265074574
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.9698303265074574
  val_episodes: 54
  val_success: 1.0
- setting: trial 3
  params:
    people:
      appearance_weight: 0.556122946646858
      descriptor_gate: 0.5947682271266518
      reid_distance: 0.03535472931576668
      delete_after_s: 0.8639672414560537
    crowd:
      hidden_keep_s: 2.4517856609649664
      yield_margin_m: 0.5398312440990488
    tracker:
      accel_noise_mps2: 0.4271397294294637
      gate_chi2: 9.401289303361846
      lost_after_s: 0.9599490984043275
    lost_target:
      forecast_s: 0.6497330840201434
    speed_gain_rc_per_mps: 8.86312994075068
    kp_rc_per_m: 30.85102361709367
    ki_rc_per_m_s: 2.763659026972276
    kd_rc_s_per_m: 15.72658893440428
    bearing_gain_rc_per_rad: 93.49430594811257
    headway_s: 0.8209932298479351
    max_throttle_rc: 24.855063789653062
  train_score: 0.9698435525118873
  val_score: 0.7279511832350136
  val_episodes: 54
  val_success: 0.7777777777777778
- setting: trial 10
  params:
    people:
      appearance_weight: 0.7830130846959329
      descriptor_gate: 0.36098887816045805
      reid_distance: 0.04468421173362679
      delete_after_s: 1.0054777001151916
    crowd:
      hidden_keep_s: 2.562165649356262
      yield_margin_m: 0.5051629068852155
    tracker:
      accel_noise_mps2: 1.8622995494984589
      gate_chi2: 8.355908459849958
      lost_after_s: 1.869907910995748
    lost_target:
      forecast_s: 1.3547938122918284
    speed_gain_rc_per_mps: 18.276327198286896
    kp_rc_per_m: 66.70813617262495
    ki_rc_per_m_s: 12.747923158601594
    kd_rc_s_per_m: 41.34525223283995
    bearing_gain_rc_per_rad: 87.40980505005145
    headway_s: 0.7339525761981331
    max_throttle_rc: 43.015088243541186
  train_score: 0.9672209993989803
  val_score: 0.8878059702793359
  val_episodes: 54
  val_success: 0.9259259259259259
- setting: trial 1
  params:
    people:
      appearance_weight: 2.597742757002249
      descriptor_gate: 0.5001705379274327
      reid_distance: 0.12168404828523058
      delete_after_s: 2.942269524028463
    crowd:
      hidden_keep_s: 8.192427077950512
      yield_margin_m: 0.3961095216896989
    tracker:
      accel_noise_mps2: 2.07263041282964
      gate_chi2: 4.968121901170413
      lost_after_s: 2.0277867575843143
    lost_target:
      forecast_s: 0.615377232299902
    speed_gain_rc_per_mps: 38.06341209673543
    kp_rc_per_m: 21.248975533883833
    ki_rc_per_m_s: 8.29323879981047
    kd_rc_s_per_m: 21.16444896837016
    bearing_gain_rc_per_rad: 237.84481088806825
    headway_s: 0.45615033221654855
    max_throttle_rc: 48.42169744343242
  train_score: 0.9599349269402612
  val_score: 0.9353514234660796
  val_episodes: 54
  val_success: 0.9814814814814815
