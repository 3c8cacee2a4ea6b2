"""Placeholder package: filled by its own issue (see the issue tracker)."""
