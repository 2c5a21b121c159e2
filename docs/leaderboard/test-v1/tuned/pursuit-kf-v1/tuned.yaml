follower: pursuit-kf-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 20
params:
  tracker:
    accel_noise_mps2: 2.554518510127804
    gate_chi2: 13.214619160655738
    lost_after_s: 0.6827510067401434
  lost_target:
    forecast_s: 0.42337113569084567
  speed_gain_rc_per_mps: 34.598939211891725
  lookahead_min_m: 0.7430893053677938
  lookahead_gain_s: 0.912731839040541
  integral_weight: 0.5399281420638191
  gap_weight: 20.168029904338695
  rate_weight: 0.8133686791037711
  accel_weight: 0.2295961846441808
val_score: 0.8802475236546977
default_val_score: 0.7927477989214377
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.7927477989214377
  val_episodes: 54
  val_success: 0.8333333333333334
- setting: trial 14
  params:
    tracker:
      accel_noise_mps2: 1.7856040018090977
      gate_chi2: 23.027182021917177
      lost_after_s: 0.5252003924955471
    lost_target:
      forecast_s: 0.4573362250569596
    speed_gain_rc_per_mps: 23.449054003380013
    lookahead_min_m: 1.2721468959829698
    lookahead_gain_s: 0.768551457960418
    integral_weight: 0.28654693196176195
    gap_weight: 28.14264076873541
    rate_weight: 0.317798441904732
    accel_weight: 0.32761660043583596
  train_score: 0.9713248961688759
  val_score: 0.825158694309421
  val_episodes: 54
  val_success: 0.8518518518518519
- setting: trial 20
  params:
    tracker:
      accel_noise_mps2: 2.554518510127804
      gate_chi2: 13.214619160655738
      lost_after_s: 0.6827510067401434
    lost_target:
      forecast_s: 0.42337113569084567
    speed_gain_rc_per_mps: 34.598939211891725
    lookahead_min_m: 0.7430893053677938
    lookahead_gain_s: 0.912731839040541
    integral_weight: 0.5399281420638191
    gap_weight: 20.168029904338695
    rate_weight: 0.8133686791037711
    accel_weight: 0.2295961846441808
  train_score: 0.9711948788199555
  val_score: 0.8802475236546977
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 22
  params:
    tracker:
      accel_noise_mps2: 2.7712522751439836
      gate_chi2: 20.849876467185748
      lost_after_s: 0.8672551120667582
    lost_target:
      forecast_s: 0.4153930465199231
    speed_gain_rc_per_mps: 35.93115309128367
    lookahead_min_m: 1.2814895388613912
    lookahead_gain_s: 0.6298874564369537
    integral_weight: 0.5701438981736919
    gap_weight: 23.331242351213568
    rate_weight: 1.8499385887371997
    accel_weight: 0.2334586550981625
  train_score: 0.9706408021954894
  val_score: 0.8425314428242336
  val_episodes: 54
  val_success: 0.8703703703703703
