"""Exceptions of the transfer package (all are ``ValueError``s: they report bad descriptions or
parameters, naming the argument, the bad value and what is valid)."""


class TransferError(ValueError):
    """Root of all transfer errors."""


class InvalidHand(TransferError):
    """A hand description is inconsistent or out of range."""


class InvalidObject(TransferError):
    """An object (column) description is inconsistent or out of range."""


class InvalidParameter(TransferError):
    """A solver or planner parameter is out of range."""


class Unreachable(TransferError):
    """The hand cannot reach or envelop the object."""
