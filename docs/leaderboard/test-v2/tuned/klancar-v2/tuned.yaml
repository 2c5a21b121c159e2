follower: klancar-v2
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 0
params:
  people:
    appearance_weight: 0.8558894657793086
    descriptor_gate: 0.4718352148675887
    reid_distance: 0.07914705765436018
    delete_after_s: 1.7711845940916218
  crowd:
    hidden_keep_s: 4.812893194050142
    yield_margin_m: 0.5344205847999921
  tracker:
    accel_noise_mps2: 0.7418977999928055
    gate_chi2: 20.50238113291643
    lost_after_s: 2.901889453352779
  lost_target:
    forecast_s: 1.143571341416711
  speed_gain_rc_per_mps: 32.71037633289326
  k_x: 1.0974717865865653
  k_y: 3.451760853996757
  k_theta: 8.00200824711684
  window_s: 1.2841442327915478
  min_gap_m: 0.6522775798209244
val_score: 0.6599421651477189
default_val_score: 0.47814370557922226
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.47814370557922226
  val_episodes: 420
  val_success: 0.6333333333333333
- setting: trial 23
  params:
    people:
      appearance_weight: 0.5989907726053457
      descriptor_gate: 0.3195789467450586
      reid_distance: 0.13416842526312178
      delete_after_s: 1.978380360184078
    crowd:
      hidden_keep_s: 6.13383693924802
      yield_margin_m: 0.33437068544654786
    tracker:
      accel_noise_mps2: 1.3381163760530062
      gate_chi2: 22.92979150123831
      lost_after_s: 1.245890576839736
    lost_target:
      forecast_s: 1.3523076798710907
    speed_gain_rc_per_mps: 27.298471061229844
    k_x: 0.6881383782059275
    k_y: 2.825754025680868
    k_theta: 8.889115370106333
    window_s: 1.1757987939838523
    min_gap_m: 0.8757695921558731
  train_score: 0.633349024069755
  val_score: 0.6129884425606505
  val_episodes: 420
  val_success: 0.6738095238095239
- setting: trial 3
  params:
    people:
      appearance_weight: 0.34348146513886796
      descriptor_gate: 0.31366984692418015
      reid_distance: 0.0751054917193137
      delete_after_s: 1.484224086348265
    crowd:
      hidden_keep_s: 9.895364542533036
      yield_margin_m: 0.12653360806102104
    tracker:
      accel_noise_mps2: 0.373925360251188
      gate_chi2: 5.375798889221359
      lost_after_s: 2.0633924787565756
    lost_target:
      forecast_s: 0.8572415255875208
    speed_gain_rc_per_mps: 21.32087704997072
    k_x: 0.43926066009164705
    k_y: 0.858593023294423
    k_theta: 0.6959393188729558
    window_s: 3.6253183578610937
    min_gap_m: 0.6829097708091683
  train_score: 0.6153794907887921
  val_score: 0.4376885596624647
  val_episodes: 420
  val_success: 0.5404761904761904
- setting: trial 0
  params:
    people:
      appearance_weight: 0.8558894657793086
      descriptor_gate: 0.4718352148675887
      reid_distance: 0.07914705765436018
      delete_after_s: 1.7711845940916218
    crowd:
      hidden_keep_s: 4.812893194050142
      yield_margin_m: 0.5344205847999921
    tracker:
      accel_noise_mps2: 0.7418977999928055
      gate_chi2: 20.50238113291643
      lost_after_s: 2.901889453352779
    lost_target:
      forecast_s: 1.143571341416711
    speed_gain_rc_per_mps: 32.71037633289326
    k_x: 1.0974717865865653
    k_y: 3.451760853996757
    k_theta: 8.00200824711684
    window_s: 1.2841442327915478
    min_gap_m: 0.6522775798209244
  train_score: 0.5714782193430211
  val_score: 0.6599421651477189
  val_episodes: 420
  val_success: 0.7047619047619048
