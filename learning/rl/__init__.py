"""Reinforcement learning algorithms: Q-learning with successor features (SF, SFR) and GPI; SAC."""
