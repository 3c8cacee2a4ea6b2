"""ARI's controllers: diff-drive base, head, joint trajectories (ruckig), play_motion, the limit guard."""

import sim  # noqa: F401  (sets the off-screen GL default before MuJoCo is imported)
