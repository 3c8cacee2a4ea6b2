"""How learned controllers are scored: common world seeds, scripted references, paired statistics,
the posterior diagnostic and the headroom check (issue 12)."""
