"""Perception of people from ARI's cameras: detection, re-identification, tracking, landmarks, datasets, evaluation."""
