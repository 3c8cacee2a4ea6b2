"""The project's own exceptions: one small hierarchy, so callers can catch what they expect."""


class AriTwinError(Exception):
    """Base of every error the ARI twin raises on purpose."""


class ConfigError(AriTwinError, ValueError):
    """A configuration value is invalid (names the field and what is valid)."""


class ModelError(AriTwinError):
    """A model file is missing, does not compile, or lacks a named element."""


class MotionFileError(AriTwinError, ValueError):
    """A joint trajectory or play_motion file is malformed (names the motion, the point and the joint)."""


class SimulationDivergedError(AriTwinError, RuntimeError):
    """MuJoCo raised a warning that means the simulation state can no longer be trusted."""
