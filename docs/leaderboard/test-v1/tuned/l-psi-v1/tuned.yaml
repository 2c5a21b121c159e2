follower: l-psi-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 17
params:
  tracker:
    accel_noise_mps2: 3.6990844779015775
    gate_chi2: 11.563154891850786
    lost_after_s: 1.4723011135557473
  lost_target:
    forecast_s: 0.6279621099318251
  speed_gain_rc_per_mps: 26.384555121701904
  separation_gain_per_s: 0.7167768691698846
  bearing_gain_per_s: 0.6408544804394223
  heading_speed_mps: 0.17616460705945725
  min_gap_m: 1.1790389090230837
val_score: 0.9101339039790589
default_val_score: 0.8638326674957318
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.8638326674957318
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 14
  params:
    tracker:
      accel_noise_mps2: 3.772614503181549
      gate_chi2: 13.872047480311439
      lost_after_s: 0.9341143783094782
    lost_target:
      forecast_s: 0.538301041307748
    speed_gain_rc_per_mps: 27.328193796938447
    separation_gain_per_s: 1.655428609354237
    bearing_gain_per_s: 0.563773280392996
    heading_speed_mps: 0.2129729292709181
    min_gap_m: 0.9639139472193963
  train_score: 0.9721044725962028
  val_score: 0.902574294978642
  val_episodes: 54
  val_success: 0.9444444444444444
- setting: trial 17
  params:
    tracker:
      accel_noise_mps2: 3.6990844779015775
      gate_chi2: 11.563154891850786
      lost_after_s: 1.4723011135557473
    lost_target:
      forecast_s: 0.6279621099318251
    speed_gain_rc_per_mps: 26.384555121701904
    separation_gain_per_s: 0.7167768691698846
    bearing_gain_per_s: 0.6408544804394223
    heading_speed_mps: 0.17616460705945725
    min_gap_m: 1.1790389090230837
  train_score: 0.9708333573110566
  val_score: 0.9101339039790589
  val_episodes: 54
  val_success: 0.9444444444444444
- setting: trial 21
  params:
    tracker:
      accel_noise_mps2: 3.1204808152607675
      gate_chi2: 9.518541332157065
      lost_after_s: 1.2177345471613619
    lost_target:
      forecast_s: 0.5251069977496052
    speed_gain_rc_per_mps: 30.768834932969142
    separation_gain_per_s: 0.4361685982123213
    bearing_gain_per_s: 0.6539687190253411
    heading_speed_mps: 0.05262076906244578
    min_gap_m: 1.1538642073225276
  train_score: 0.9691361318340957
  val_score: 0.8873482490529866
  val_episodes: 54
  val_success: 0.9259259259259259
