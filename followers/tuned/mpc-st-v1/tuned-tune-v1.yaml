follower: mpc-st-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 23
params:
  tracker:
    accel_noise_mps2: 1.1151968480251577
    gate_chi2: 4.6901896286951805
    lost_after_s: 2.7935307022414406
  lost_target:
    forecast_s: 0.5267876501041444
  speed_gain_rc_per_mps: 31.10723939320102
  problem:
    w_position: 0.4573613369522869
    w_speed: 2.629403861611313
    w_view: 1.9444647416278653
    w_steer_rate: 3.7810176515396705
    w_accel_rate: 0.13577547916228486
    min_distance_m: 0.6461447390770203
    timing: iterations
val_score: 0.8816281186122973
default_val_score: 0.7017864530558424
rescored:
- setting: default
  params:
    problem:
      timing: iterations
  train_score: null
  val_score: 0.7017864530558424
  val_episodes: 54
  val_success: 0.8148148148148148
- setting: trial 23
  params:
    tracker:
      accel_noise_mps2: 1.1151968480251577
      gate_chi2: 4.6901896286951805
      lost_after_s: 2.7935307022414406
    lost_target:
      forecast_s: 0.5267876501041444
    speed_gain_rc_per_mps: 31.10723939320102
    problem:
      w_position: 0.4573613369522869
      w_speed: 2.629403861611313
      w_view: 1.9444647416278653
      w_steer_rate: 3.7810176515396705
      w_accel_rate: 0.13577547916228486
      min_distance_m: 0.6461447390770203
      timing: iterations
  train_score: 0.9554746762831148
  val_score: 0.8816281186122973
  val_episodes: 54
  val_success: 0.9444444444444444
- setting: trial 13
  params:
    tracker:
      accel_noise_mps2: 2.210687932417159
      gate_chi2: 5.591974390715661
      lost_after_s: 2.097172199511741
    lost_target:
      forecast_s: 1.2048061784673318
    speed_gain_rc_per_mps: 29.551102608891387
    problem:
      w_position: 0.5792864526556412
      w_speed: 2.0719379330152883
      w_view: 1.1220006103027804
      w_steer_rate: 5.31058942314346
      w_accel_rate: 0.10954116088375049
      min_distance_m: 0.7655215686775886
      timing: iterations
  train_score: 0.837866168060516
  val_score: 0.7681009363552455
  val_episodes: 54
  val_success: 0.8703703703703703
- setting: trial 6
  params:
    tracker:
      accel_noise_mps2: 2.339735766257137
      gate_chi2: 4.77904320067566
      lost_after_s: 2.5624512502467707
    lost_target:
      forecast_s: 0.5114164973667188
    speed_gain_rc_per_mps: 39.17608127546885
    problem:
      w_position: 0.9040162987562397
      w_speed: 2.7277147656494627
      w_view: 2.1312990480627567
      w_steer_rate: 7.643893155048546
      w_accel_rate: 0.05988879692356143
      min_distance_m: 0.7979648738034867
      timing: iterations
  train_score: 0.8090734432777248
  val_score: 0.7604190254285468
  val_episodes: 54
  val_success: 0.8333333333333334
