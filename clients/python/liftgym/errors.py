"""Exceptions raised by the liftgym client.

Every failure is a :class:`LiftgymError`. A call the server refused raises the subclass that
matches the server's status code (``liftgym.v1.StatusCode``), carrying the server's message
verbatim in :attr:`LiftgymError.message`. Failures detected by the client itself (no reply in
time, an action that cannot be converted, a malformed reply) use the same classes, so one
``except`` clause covers both.

Some classes also derive from the matching built-in exception (``ValueError``,
``LookupError``, ``TimeoutError``) so that generic code catching those keeps working.
"""

from __future__ import annotations

from typing import Dict, Optional, Type

__all__ = [
    "LiftgymError",
    "InvalidArgumentError",
    "NotFoundError",
    "FailedPreconditionError",
    "VersionMismatchError",
    "ResourceExhaustedError",
    "UnavailableError",
    "AbortedError",
    "DeadlineExceededError",
    "NoReplyError",
    "InternalError",
    "UnimplementedError",
    "error_for_code",
]


class LiftgymError(Exception):
    """Base class of every liftgym client error.

    Attributes:
        code: the status code name, e.g. ``"INVALID_ARGUMENT"`` (see liftgym.proto).
        message: the server's message as sent (or the client's own, for client-side errors).
        call: the call that failed (``"step"``, ``"make"``, ...), or None.
        endpoint: the server endpoint the call went to, or None.
        env_index: for a vector env, the index of the sub-env that failed, else None.
    """

    code: str = "UNKNOWN"

    def __init__(
        self,
        message: str,
        *,
        code: Optional[str] = None,
        call: Optional[str] = None,
        endpoint: Optional[str] = None,
        env_index: Optional[int] = None,
    ) -> None:
        super().__init__(message)
        if code is not None:
            self.code = code
        self.message = message
        self.call = call
        self.endpoint = endpoint
        self.env_index = env_index

    def __str__(self) -> str:
        where = []
        if self.env_index is not None:
            where.append(f"env {self.env_index}")
        if self.call:
            where.append(f"{self.call} to {self.endpoint}" if self.endpoint else self.call)
        suffix = f" ({', '.join(where)})" if where else ""
        return f"{self.message}{suffix}"

    def __repr__(self) -> str:
        return f"{type(self).__name__}(code={self.code!r}, message={self.message!r})"


class InvalidArgumentError(LiftgymError, ValueError):
    """A request field (action, option, seed, ...) is malformed or out of range."""

    code = "INVALID_ARGUMENT"


class NotFoundError(LiftgymError, LookupError):
    """Unknown env id, or an env handle that is not open (closed, or reaped after idling)."""

    code = "NOT_FOUND"


class FailedPreconditionError(LiftgymError):
    """The call is not valid in the env's state, e.g. step before reset or after the episode ended."""

    code = "FAILED_PRECONDITION"


class VersionMismatchError(LiftgymError):
    """The server speaks an incompatible major version of the liftgym protocol."""

    code = "VERSION_MISMATCH"


class ResourceExhaustedError(LiftgymError):
    """A size or count limit was hit (message size cap, too many envs in one session)."""

    code = "RESOURCE_EXHAUSTED"


class UnavailableError(LiftgymError):
    """The backend cannot serve now (hardware busy, reset pending)."""

    code = "UNAVAILABLE"


class AbortedError(LiftgymError):
    """The backend ended the episode (safety stop, device fault)."""

    code = "ABORTED"


class DeadlineExceededError(LiftgymError, TimeoutError):
    """The backend did not complete in time, or no reply arrived within the call's timeout."""

    code = "DEADLINE_EXCEEDED"


class NoReplyError(DeadlineExceededError):
    """No reply arrived within the client's timeout (server down, wrong endpoint, or stuck)."""


class InternalError(LiftgymError):
    """A bug in the server, or a reply the client cannot understand."""

    code = "INTERNAL"


class UnimplementedError(LiftgymError):
    """A call or option the server does not support."""

    code = "UNIMPLEMENTED"


_BY_CODE: Dict[str, Type[LiftgymError]] = {
    cls.code: cls
    for cls in (
        InvalidArgumentError,
        NotFoundError,
        FailedPreconditionError,
        VersionMismatchError,
        ResourceExhaustedError,
        UnavailableError,
        AbortedError,
        DeadlineExceededError,
        InternalError,
        UnimplementedError,
    )
}


def error_for_code(code: str) -> Type[LiftgymError]:
    """The exception class for a status code name; :class:`InternalError` for unknown codes."""
    return _BY_CODE.get(code, InternalError)
