# Paper-scale run: 3 types × 2 families × 20 seeds, both phases, no continuous table, no figures
# (the speed target of issue #5: `riskwarn evaluate --config configs/paper_scale.yaml --workers 2`).

families: [riskwarn/Following-v0, riskwarn/Intersection-v0]
driver_types: {defensive: 1.0, normal: 0.5, confident: 0.04}
seeds: 20
estimation_first_seed: 0
warning_first_seed: 100000
estimators: [linear, posterior]
warning_estimator: posterior
continuous_risk_factors: []
continuous_seeds: 3
backend: process
workers: 2
ray_address: null
figures: false
env_config: {}
warning_env_config:
  riskwarn/Following-v0:
    scenario_ranges:
      lead_deceleration_mps2: [1.0, 3.0]
      lead_undershoot_mps: [0.0, 2.0]
      motorcycle_speed_delta_mps: [1.0, 3.0]
      time_gap_s: [1.0, 2.0]
  riskwarn/Intersection-v0:
    scenario_ranges:
      first_offset_s: [1.0, 2.5]
      second_gap_s: [1.0, 2.0]
warning_config: {}
planner_config: {}
