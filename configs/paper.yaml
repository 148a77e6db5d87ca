# riskwarn evaluate --config configs/paper.yaml: the paper's two-phase protocol (Sect. IV) — the paper
# reproduction (`riskwarn evaluate` without --config runs the population evaluation, configs/population.yaml).
# Every key is optional (a partial update of EvaluationConfig's defaults, which are exactly this file),
# unknown keys are rejected. Each CLI flag has its key here (--seeds, --workers, --backend,
# --ray-address, --no-figures -> figures: false). A config file without `protocol` is a paper config.

protocol: paper

families: [riskwarn/Following-v0, riskwarn/Intersection-v0]
driver_types: {defensive: 1.0, normal: 0.5, confident: 0.04}
seeds: 50
estimation_first_seed: 0
warning_first_seed: 100000
estimators: [linear, posterior]
warning_estimator: posterior
continuous_risk_factors: [0.04, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
continuous_seeds: 3
backend: process
workers: 2
ray_address: null
figures: true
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
