"""Simulated people: avatars, the social force model, groups and speech."""
