"""The exceptions lfd_sim raises for errors a user can cause.

Every error that bad input can provoke is a subclass of :class:`LfdSimError`, so a
caller (or a command line) can catch one class and print one line. Messages name the
file, field or value at fault, what was expected and, where there is a finite set,
the valid choices.
"""

from __future__ import annotations


class LfdSimError(Exception):
    """Base class of every error lfd_sim raises on purpose."""


class InputError(LfdSimError, ValueError):
    """An argument has the wrong shape, type, range or contains NaN/inf."""


class NumericalError(LfdSimError, ArithmeticError):
    """A numerical method failed (e.g. Cholesky of a covariance even after jitter)."""


class DemonstrationFileError(LfdSimError):
    """A demonstrations file is missing, unreadable or violates the format."""


class ModelError(LfdSimError):
    """An MJCF model cannot be loaded or lacks a named joint, body, site or camera."""


class KinematicsError(LfdSimError):
    """Inverse kinematics cannot reach a target (the residual is in the message)."""


class SimulationDiverged(LfdSimError):
    """MuJoCo raised a warning or the state became non-finite during a rollout."""


class RenderError(LfdSimError):
    """No OpenGL context can be made for headless rendering."""


class PolicyFileError(LfdSimError):
    """A saved policy file is missing, unreadable or violates the format."""


class PlanError(LfdSimError):
    """A policy's plan is malformed (wrong shape, NaN, joints outside their limits, neither a Plan nor a controller)."""


class DatasetFormatError(LfdSimError):
    """An exported data set (robomimic HDF5, LeRobot folder) is missing, of another format or lacks a field."""


class StatesFileError(LfdSimError):
    """A trial's states file (lfd_sim.sim.states) is missing, unreadable or lacks a field."""


class ControllerError(LfdSimError):
    """A controller raised or returned a malformed action (wrong shape, NaN); ``failure`` is the trial's
    failure reason ("controller error" or "invalid action"), the message its detail."""

    def __init__(self, failure: str, detail: str) -> None:
        super().__init__(detail)
        self.failure = failure


class OptionalDependencyError(LfdSimError, ImportError):
    """A feature needs an optional package that is not installed; the message names the extra to install."""
