# riskwarn evaluate --config configs/population_learned.yaml: the default population evaluation
# (configs/population.yaml) plus the committed learned warning policies as the `learned` system.
# Run into the same --out as the default and only the policies' drives are added (warning_policies is not
# part of the run's fingerprint; each learned episode's key carries its model file's content hash).
# Needs the rl extra (stable-baselines3).
protocol: population
warning_policies:
  riskwarn/Following-v1: models/ppo_FollowingWarning-v1_env/model.zip
  riskwarn/Intersection-v1: models/ppo_IntersectionWarning-v1_env/model.zip
