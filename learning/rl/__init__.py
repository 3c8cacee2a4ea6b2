"""Reinforcement learning algorithms: SAC, PEARL and RBF-PEARL; Q-learning with successor features (SF, SFR) and GPI."""
