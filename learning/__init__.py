"""Learning: RL algorithms (SAC, PEARL, RBF-PEARL, QL / SF-QL / SFR-QL), gymnasium environments, experiments."""
