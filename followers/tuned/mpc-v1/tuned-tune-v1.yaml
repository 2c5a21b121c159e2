follower: mpc-v1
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
val_score: 0.6767405838519206
default_val_score: 0.6767405838519206
rescored:
- setting: default
  params:
    problem:
      timing: iterations
  train_score: null
  val_score: 0.6767405838519206
  val_episodes: 54
  val_success: 0.7962962962962963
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
  train_score: 0.7019333079815901
  val_score: 0.6461968414707294
  val_episodes: 54
  val_success: 0.7037037037037037
- setting: trial 3
  params:
    tracker:
      accel_noise_mps2: 1.0979425436992882
      gate_chi2: 4.1401341931120355
      lost_after_s: 1.9676158421048682
    lost_target:
      forecast_s: 1.6466105899893273
    speed_gain_rc_per_mps: 26.59268989061649
    problem:
      w_position: 4.171893302981355
      w_speed: 0.8153604125489862
      w_view: 0.8162498886922572
      w_steer_rate: 2.506809965134726
      w_accel_rate: 1.2423169084491192
      min_distance_m: 0.6421578301404889
      timing: iterations
  train_score: 0.6835018422314726
  val_score: 0.43108744624714357
  val_episodes: 54
  val_success: 0.5740740740740741
- setting: trial 0
  params:
    tracker:
      accel_noise_mps2: 1.0352680859751666
      gate_chi2: 14.834226868325153
      lost_after_s: 1.9274611153934387
    lost_target:
      forecast_s: 1.4987430025931732
    speed_gain_rc_per_mps: 19.827917976861663
    problem:
      w_position: 1.5993783676618296
      w_speed: 0.2999620073169282
      w_view: 6.548254871036741
      w_steer_rate: 17.49103698339595
      w_accel_rate: 0.29231630608217063
      min_distance_m: 1.1542075266578653
      timing: iterations
  train_score: 0.6371302448637857
  val_score: 0.641778277893055
  val_episodes: 54
  val_success: 0.7592592592592593
