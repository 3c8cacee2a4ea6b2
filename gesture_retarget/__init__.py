"""Gesture retargeting: the pose format, Pinocchio IK onto ARI's arms and head, ruckig smoothing, limit checks."""
