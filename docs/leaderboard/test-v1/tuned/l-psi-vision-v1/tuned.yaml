follower: l-psi-vision-v1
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
val_score: 0.8628095466472792
default_val_score: 0.8628095466472792
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.8628095466472792
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 23
  params:
    in_view_threshold: 0.25844580442397713
    max_relative_range_sigma: 0.8791059986760664
    max_bearing_sigma_rad: 0.12952593315032587
    tracker:
      accel_noise_mps2: 3.942280270246329
      gate_chi2: 23.09049219563497
      lost_after_s: 1.0644680303907732
    lost_target:
      forecast_s: 1.0941217936696983
    speed_gain_rc_per_mps: 31.52330005936101
    separation_gain_per_s: 2.1612640196936432
    bearing_gain_per_s: 0.6528852457204404
    heading_speed_mps: 0.10871063084901035
    min_gap_m: 0.9844525453881633
  train_score: 0.9752785678494674
  val_score: 0.8005671736111464
  val_episodes: 54
  val_success: 0.8703703703703703
- setting: trial 15
  params:
    in_view_threshold: 0.3304859672280745
    max_relative_range_sigma: 0.8393068965708946
    max_bearing_sigma_rad: 0.13208305304550025
    tracker:
      accel_noise_mps2: 3.396010600392429
      gate_chi2: 18.388096372167887
      lost_after_s: 1.2598782318613633
    lost_target:
      forecast_s: 0.818763629063819
    speed_gain_rc_per_mps: 17.454797107897456
    separation_gain_per_s: 2.4696380706951406
    bearing_gain_per_s: 0.4030357738013992
    heading_speed_mps: 0.07984535918649907
    min_gap_m: 1.0701152782678511
  train_score: 0.9750635583145414
  val_score: 0.815800938750474
  val_episodes: 54
  val_success: 0.8703703703703703
- setting: trial 18
  params:
    in_view_threshold: 0.3125474746152498
    max_relative_range_sigma: 0.899780682981203
    max_bearing_sigma_rad: 0.14292522505481706
    tracker:
      accel_noise_mps2: 3.5954442242958815
      gate_chi2: 17.95236558010122
      lost_after_s: 1.1347088840885642
    lost_target:
      forecast_s: 1.3882815057987439
    speed_gain_rc_per_mps: 34.79377062155811
    separation_gain_per_s: 1.430729462008272
    bearing_gain_per_s: 0.46364968021766934
    heading_speed_mps: 0.16505052987681296
    min_gap_m: 1.0691287688725875
  train_score: 0.9749517299030143
  val_score: 0.833938752502426
  val_episodes: 54
  val_success: 0.8888888888888888
