follower: mpc-v3
suite: tune-v1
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
  problem:
    w_position: 1.0974717865865653
    w_speed: 0.5117279648784191
    w_view: 7.474651008148628
    w_steer_rate: 0.6497915076728414
    w_accel_rate: 0.07468417772099228
    min_distance_m: 0.614152878208228
    timing: iterations
val_score: 0.7738842025290842
default_val_score: 0.7331999641307939
rescored:
- setting: default
  params:
    problem:
      timing: iterations
  train_score: null
  val_score: 0.7331999641307939
  val_episodes: 54
  val_success: 0.8333333333333334
- setting: trial 23
  params:
    people:
      appearance_weight: 0.33505840848218565
      descriptor_gate: 0.5511210504898434
      reid_distance: 0.0586441965370306
      delete_after_s: 1.2206056643957124
    crowd:
      hidden_keep_s: 5.125291152252736
      yield_margin_m: 0.5204318831932355
    tracker:
      accel_noise_mps2: 1.1244079407004945
      gate_chi2: 10.429843000053781
      lost_after_s: 2.5511693496687524
    lost_target:
      forecast_s: 0.4655445542271799
    speed_gain_rc_per_mps: 28.462130586919972
    problem:
      w_position: 1.1067221731979662
      w_speed: 0.7291188418818297
      w_view: 8.47898456699503
      w_steer_rate: 1.8092408002220957
      w_accel_rate: 0.08769680557889345
      min_distance_m: 0.7599159373361616
      timing: iterations
  train_score: 0.8326811832273763
  val_score: 0.758824361809786
  val_episodes: 54
  val_success: 0.8518518518518519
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
    problem:
      w_position: 1.0974717865865653
      w_speed: 0.5117279648784191
      w_view: 7.474651008148628
      w_steer_rate: 0.6497915076728414
      w_accel_rate: 0.07468417772099228
      min_distance_m: 0.614152878208228
      timing: iterations
  train_score: 0.781898696330807
  val_score: 0.7738842025290842
  val_episodes: 54
  val_success: 0.8703703703703703
- setting: trial 2
  params:
    people:
      appearance_weight: 0.1076275135912758
      descriptor_gate: 0.4279359736841446
      reid_distance: 0.08034480567433544
      delete_after_s: 1.965721791561844
    crowd:
      hidden_keep_s: 9.493732706631617
      yield_margin_m: 0.5613652243276126
    tracker:
      accel_noise_mps2: 0.5871655380050541
      gate_chi2: 8.910149486422766
      lost_after_s: 2.183604229003615
    lost_target:
      forecast_s: 0.43249603758439364
    speed_gain_rc_per_mps: 28.33683504059837
    problem:
      w_position: 1.7319745452959587
      w_speed: 0.11832105091635703
      w_view: 0.3311859529358962
      w_steer_rate: 1.6006823105040158
      w_accel_rate: 0.2669264104438317
      min_distance_m: 0.9991377392925158
      timing: iterations
  train_score: 0.7085781114428696
  val_score: 0.5416390377773675
  val_episodes: 54
  val_success: 0.6851851851851852
