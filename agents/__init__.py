"""RL drivers with stable-baselines3: train (``python -m agents.train``) and compare (``python -m agents.compare``).

Not installed with the package; run from the repository root. Needs the ``rl`` extra.
"""
