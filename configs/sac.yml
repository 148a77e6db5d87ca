# SAC hyperparameters for `python -m agents.train --algo sac` (RL-Zoo style; see configs/ppo.yml).
default:
  n_timesteps: !!float 5e4
  policy: MlpPolicy
  n_envs: 1
  vec_env: dummy
  reward: env
  warning_penalty: 0.02
  observe_warnings: true
  env_kwargs: {}
  policy_kwargs: {net_arch: [64, 64]}
  learning_starts: 1000
  batch_size: 256
  buffer_size: 100000
  learning_rate: !!float 3e-4
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
riskwarn/Following-v0: {}
riskwarn/Intersection-v0: {}
# The calm-start families as PPO trains them (bare env, VecNormalize). Tried once at the intersection on
# the tuning seeds 3000-3049: 6e4 steps learned to wait (docs/rl.md), so PPO is the -v1 driver.
riskwarn/Following-v1: &driving_v1
  n_timesteps: !!float 6e4
  warning_wrapper: auto
  observe_warnings: false
  normalize: true
  gamma: 0.995
riskwarn/Intersection-v1: *driving_v1
