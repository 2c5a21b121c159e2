follower: mpc-v2
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: default
params:
  problem:
    timing: iterations
val_score: 0.6894302351387565
default_val_score: 0.6894302351387565
rescored:
- setting: default
  params:
    problem:
      timing: iterations
  train_score: null
  val_score: 0.6894302351387565
  val_episodes: 54
  val_success: 0.7962962962962963
- setting: trial 19
  params:
    tracker:
      accel_noise_mps2: 0.7004265853841973
      gate_chi2: 8.519188754629988
      lost_after_s: 2.703788905430694
    lost_target:
      forecast_s: 0.8486928668585754
    speed_gain_rc_per_mps: 6.3505613472015225
    problem:
      w_position: 0.5633247167339123
      w_speed: 1.3589005840044708
      w_view: 2.3541349961894387
      w_steer_rate: 5.962753002158048
      w_accel_rate: 1.8761912747710983
      min_distance_m: 1.0361084964966123
      timing: iterations
  train_score: 0.8250520914407264
  val_score: 0.6578788665721137
  val_episodes: 54
  val_success: 0.7222222222222222
- setting: trial 1
  params:
    tracker:
      accel_noise_mps2: 0.9752998351670884
      gate_chi2: 11.328053892094859
      lost_after_s: 2.799110923390185
    lost_target:
      forecast_s: 0.45627932803535126
    speed_gain_rc_per_mps: 8.049525489553925
    problem:
      w_position: 0.21344898912076218
      w_speed: 1.511798895762748
      w_view: 4.1985078951584285
      w_steer_rate: 12.381739396810259
      w_accel_rate: 4.531131735630972
      min_distance_m: 1.1594109949517066
      timing: iterations
  train_score: 0.7618775661452367
  val_score: 0.6672758551551567
  val_episodes: 54
  val_success: 0.7222222222222222
- setting: trial 13
  params:
    tracker:
      accel_noise_mps2: 0.7379083160805017
      gate_chi2: 10.16443384809551
      lost_after_s: 2.239331778265611
    lost_target:
      forecast_s: 0.6481009066899026
    speed_gain_rc_per_mps: 6.25284805849044
    problem:
      w_position: 0.5070068918247513
      w_speed: 1.7263932226750132
      w_view: 3.8124677779023326
      w_steer_rate: 10.06751527805848
      w_accel_rate: 3.2245527448368954
      min_distance_m: 1.1073535035245847
      timing: iterations
  train_score: 0.7613293198520642
  val_score: 0.68113365669012
  val_episodes: 54
  val_success: 0.7407407407407407
