follower: l-psi-v2
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: default
params: {}
val_score: 0.7585936959872839
default_val_score: 0.7585936959872839
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.7585936959872839
  val_episodes: 420
  val_success: 0.8
- setting: trial 15
  params:
    people:
      appearance_weight: 0.32497325784068143
      descriptor_gate: 0.4306014601109418
      reid_distance: 0.1210909851191904
      delete_after_s: 2.4365114360601487
    crowd:
      hidden_keep_s: 5.8598963815658625
      yield_margin_m: 0.13750394097058882
    tracker:
      accel_noise_mps2: 1.4243477505310618
      gate_chi2: 6.512432908832814
      lost_after_s: 2.5618258874581703
    lost_target:
      forecast_s: 0.586573826103886
    speed_gain_rc_per_mps: 38.08358890601208
    separation_gain_per_s: 0.5475605169454464
    bearing_gain_per_s: 1.3998438848191987
    heading_speed_mps: 0.873486664443464
    min_gap_m: 0.865349442773694
  train_score: 0.6798072214797337
  val_score: 0.7220134670742328
  val_episodes: 420
  val_success: 0.7761904761904762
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
  train_score: 0.6604871657668343
  val_score: 0.6331720355472021
  val_episodes: 420
  val_success: 0.6904761904761905
- setting: trial 17
  params:
    people:
      appearance_weight: 0.27822838203929373
      descriptor_gate: 0.4879400665763702
      reid_distance: 0.1187228743456021
      delete_after_s: 2.5852169765711412
    crowd:
      hidden_keep_s: 4.055970702651923
      yield_margin_m: 0.1462103215663491
    tracker:
      accel_noise_mps2: 0.7316330711855171
      gate_chi2: 4.452896992222073
      lost_after_s: 2.460131010098457
    lost_target:
      forecast_s: 0.4106152743207456
    speed_gain_rc_per_mps: 27.815052594491487
    separation_gain_per_s: 0.3754777636972604
    bearing_gain_per_s: 1.2218397912049443
    heading_speed_mps: 0.9393231938469494
    min_gap_m: 0.855061108368412
  train_score: 0.6577224550121938
  val_score: 0.6235218120043771
  val_episodes: 420
  val_success: 0.6976190476190476
