"""Simulation of ARI in MuJoCo: loading the robot, worlds with people, cameras, ground truth, sound, video."""
