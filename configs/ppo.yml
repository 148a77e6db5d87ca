# PPO hyperparameters for `python -m agents.train --algo ppo` (RL-Zoo style: keyed by env id, `default`
# merged under each). `reward`: env | personalized_penalty | baseline_penalty. `observe_warnings`: the
# policy sees the warning features of RiskWarningObservation.
default:
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  n_envs: 4
  vec_env: dummy          # dummy | subproc
  reward: env
  warning_penalty: 0.02
  observe_warnings: true
  env_kwargs: {}
  policy_kwargs: {net_arch: [64, 64]}
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
riskwarn/Following-v0: {}
riskwarn/Intersection-v0: {}
# Drivers on the calm-start families: with the env reward and unseen warnings, the bare env (warning_wrapper:
# auto; its reward and observation, no warnings run while training, so a step costs what the env costs;
# --reward personalized_penalty puts the warning wrapper back), VecNormalize'd observations and rewards
# (saved beside the model as vecnormalize.pkl). The intersection needs a longer discount (it pays at the goal, 100-190
# steps away) and a little entropy; in following the same settings did worse (0.49 vs 0.66 mean return).
# Tuned on evaluation seeds 3000-3049 only, never reported (docs/rl.md).
riskwarn/Following-v1:
  n_timesteps: !!float 2e5
  n_envs: 8
  warning_wrapper: auto
  observe_warnings: false
  normalize: true
riskwarn/Intersection-v1:
  n_timesteps: !!float 4e5
  n_envs: 8
  warning_wrapper: auto
  observe_warnings: false
  normalize: true
  n_steps: 512
  gamma: 0.995
  ent_coef: 0.005
# The warning task: the action is warn / no warning, the reward is the task's own (per step against the
# driver's wish, a crash costs); the observation includes the running robust α̂ and the signal at it.
riskwarn/FollowingWarning-v1: &warning_task
  reward: env
  observe_warnings: false
  env_kwargs: {config: {observe_estimate: true}}
  n_timesteps: !!float 5e4
  ent_coef: 0.01
riskwarn/IntersectionWarning-v1: *warning_task
