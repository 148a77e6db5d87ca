"""An RL policy drives the envs (tiny stable-baselines3 budgets)."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import riskwarn_env  # noqa: F401  (registers the ids)


@pytest.mark.parametrize("env_id", ["riskwarn/Following-v0", "riskwarn/Intersection-v0"])
def test_ppo_trains_a_few_steps_and_drives_an_episode(env_id):
    venv = make_vec_env(env_id, n_envs=2, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=128)
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        action, _ = model.predict(obs, deterministic=True)
        assert env.action_space.contains(action)
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.isfinite(reward)
        if terminated or truncated:
            break
    assert terminated or truncated
