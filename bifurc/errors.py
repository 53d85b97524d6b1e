"""Exceptions raised by bifurc.

Failures that a user can meet in a long computation (a continuation that
cannot go on, a Newton solve that does not converge) are reported as a
status in a result object; the exceptions below are for bad input and for
computations that must not return numbers (non-finite values, states out of a
model's domain).
"""
from __future__ import annotations


class BifurcError(Exception):
    """Base class of every error raised on purpose by bifurc."""


class ModelError(BifurcError, ValueError):
    """A model definition is invalid (unknown name, wrong shape, bad file)."""


class ParseError(ModelError):
    """A model file or an expression in it could not be parsed.

    Attributes
    ----------
    path : str or None
        File being parsed.
    line : int or None
        1-based line number in that file.
    token : str or None
        The offending token.
    """

    def __init__(self, message: str, *, path=None, line=None, token=None):
        where = []
        if path is not None:
            where.append(str(path))
        if line is not None:
            where.append(f"line {line}")
        prefix = ":".join(where)
        text = f"{prefix}: {message}" if prefix else message
        if token is not None:
            text += f" (offending token: {token!r})"
        super().__init__(text)
        self.path, self.line, self.token = path, line, token


class ParameterError(BifurcError, ValueError):
    """A parameter name or value is invalid for the model."""


class StartFailed(BifurcError, ValueError):
    """A computation's start did not converge: a numerical failure (the CLI exits 1), not bad input."""


class CacheError(BifurcError, OSError):
    """The cache directory (``$BIFURC_CACHE``, :func:`bifurc._cache.cache_dir`) cannot be made or written."""


class IntegrationError(BifurcError, RuntimeError):
    """A trajectory became non-finite or left the model's domain.

    Attributes
    ----------
    t : float
        Time at which the failure was detected.
    state : numpy.ndarray
        Last state known to be valid (or the offending state).
    params : dict
        Parameter values of the run.
    trajectory : Trajectory or None
        Where a backend's ``trajectory`` ran out of its step budget (``max_steps``): the steps it
        took, all valid (status ``integration_error``); None otherwise.
    run : IntegrationRun or None
        The same from :func:`bifurc.run.integrate_model`: the run of those steps (no frequencies).
    """

    trajectory = None
    run = None

    def __init__(self, message: str, *, t=None, state=None, params=None):
        parts = [message]
        if t is not None:
            parts.append(f"t = {t!r}")
        if state is not None:
            parts.append(f"state = {list(map(float, state))!r}")
        if params is not None:
            parts.append(f"params = {params!r}")
        super().__init__("; ".join(parts))
        self.t, self.state, self.params = t, state, params


class TrajectoryInterrupted(KeyboardInterrupt):
    """Ctrl-C (a KeyboardInterrupt) during a backend's ``trajectory``: still a KeyboardInterrupt to every
    caller that stops on one, with the steps integrated so far kept.

    Attributes
    ----------
    trajectory : Trajectory
        From the start to the last step finished (status ``interrupted``).
    """

    def __init__(self, trajectory):
        super().__init__(trajectory.message)
        self.trajectory = trajectory
