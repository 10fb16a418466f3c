"""The errors a command reports in one line (cli.main), defined apart from the engine that
raises them, so that the light commands (regimes, fit, figures) can catch them without
importing the engine and numba. The engine re-exports both (wallfriction.engine)."""


class SceneError(ValueError):
    """A scene that cannot be simulated; the message names the offending item."""


class SimulationError(RuntimeError):
    """The run cannot go on (NaN, or a state the scheme cannot handle)."""
