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
