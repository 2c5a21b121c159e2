follower: l-psi-v2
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
val_score: 0.89171168774845
default_val_score: 0.89171168774845
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.89171168774845
  val_episodes: 54
  val_success: 0.9259259259259259
- setting: trial 16
  params:
    people:
      appearance_weight: 0.597567135357277
      descriptor_gate: 0.5147981460531614
      reid_distance: 0.07507450390392008
      delete_after_s: 2.246079016015732
    crowd:
      hidden_keep_s: 3.3230241302017416
      yield_margin_m: 0.13571178139110007
    tracker:
      accel_noise_mps2: 1.410955026744974
      gate_chi2: 10.041439869272317
      lost_after_s: 2.881475239047031
    lost_target:
      forecast_s: 0.4767712571439761
    speed_gain_rc_per_mps: 33.65840426475473
    separation_gain_per_s: 0.4642097407317131
    bearing_gain_per_s: 1.3312224054483262
    heading_speed_mps: 0.6767576448224555
    min_gap_m: 1.1847098612100504
  train_score: 0.9715334003021144
  val_score: 0.8662510475507763
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 15
  params:
    people:
      appearance_weight: 0.22540649922376965
      descriptor_gate: 0.498168498339055
      reid_distance: 0.10117123755965214
      delete_after_s: 2.0859564771148835
    crowd:
      hidden_keep_s: 3.707719487104587
      yield_margin_m: 0.20745830925911846
    tracker:
      accel_noise_mps2: 1.4200892065987265
      gate_chi2: 9.937775955298614
      lost_after_s: 2.5732626047381584
    lost_target:
      forecast_s: 0.6689752413986232
    speed_gain_rc_per_mps: 38.94824829613322
    separation_gain_per_s: 0.5054037059143051
    bearing_gain_per_s: 1.7814901030892787
    heading_speed_mps: 0.8848082543965273
    min_gap_m: 0.9733354079590569
  train_score: 0.9702006282462912
  val_score: 0.8668603207095713
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 6
  params:
    people:
      appearance_weight: 0.34772754511277487
      descriptor_gate: 0.45033467098365676
      reid_distance: 0.0370889046257835
      delete_after_s: 2.234083451120127
    crowd:
      hidden_keep_s: 3.60465483652481
      yield_margin_m: 0.1873935215053376
    tracker:
      accel_noise_mps2: 1.159046651703838
      gate_chi2: 4.150144187207836
      lost_after_s: 2.53813807888688
    lost_target:
      forecast_s: 0.31033004762360356
    speed_gain_rc_per_mps: 28.723578787868053
    separation_gain_per_s: 0.41551242295212143
    bearing_gain_per_s: 1.464486116222821
    heading_speed_mps: 0.9640791178615663
    min_gap_m: 0.7492518861119748
  train_score: 0.9686904345234238
  val_score: 0.7685102732447934
  val_episodes: 54
  val_success: 0.8148148148148148
