"""ARI's controllers: diff-drive base, head, joint trajectories (ruckig), play_motion, the limit guard."""
