"""The base layer: the project's exceptions, atomic file output, planar geometry, the GL default.

It imports nothing of the project's own, so every other layer may use it.
"""
