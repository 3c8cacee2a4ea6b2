"""Social navigation beside the field's baselines: scenarios, robots, peer policies, Francis et al.'s metrics."""
