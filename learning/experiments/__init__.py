"""Experiments: each reads a config, trains, and writes config, metrics and plots next to each other."""
