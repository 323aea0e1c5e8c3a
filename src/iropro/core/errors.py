"""The one error type the teaching core raises for a refused user operation.

A CoreError is never a crash: its message is written for the person at the GUI (what was refused
and why, naming the action, parameter, fact or file), and the node returns it as the service's
`message` with success = false.
"""
from ..domain import DomainError


class CoreError(DomainError):
    """A user operation that the core refuses, with a message saying why."""
