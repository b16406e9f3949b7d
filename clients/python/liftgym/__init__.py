"""liftgym: a Python client for liftgym env servers (the liftgym.v1 protocol over ZeroMQ).

Envs run on a server (``liftgym serve``); this package drives them with the Gymnasium API::

    import liftgym

    print(liftgym.list_envs("tcp://127.0.0.1:5555"))
    with liftgym.make("BlockPush-v0", "tcp://127.0.0.1:5555", seed=0) as env:
        obs, info = env.reset()
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = liftgym.make_vec("BlockPush-v0", 4, "tcp://127.0.0.1:5555", seed=0)

When ``gymnasium`` is importable, envs are ``gymnasium.Env`` subclasses and spaces are
``gymnasium.spaces``; otherwise :mod:`liftgym.spaces` provides equivalent classes.

Modules: :mod:`liftgym.client` (entry points), :mod:`liftgym.env` (single env),
:mod:`liftgym.vector` (batched envs), :mod:`liftgym.spaces`, :mod:`liftgym.spec`,
:mod:`liftgym.errors`; ``_wire`` and ``_connection`` are internal.
"""

from . import errors, spaces
from ._compat import GYMNASIUM_AVAILABLE
from ._connection import PROTOCOL_MAJOR, PROTOCOL_MINOR
from .client import DEFAULT_ENDPOINT, DEFAULT_TIMEOUT_S, Client, describe_envs, list_envs, make, make_vec
from .env import LiftgymEnv
from .errors import (
    AbortedError,
    DeadlineExceededError,
    FailedPreconditionError,
    InternalError,
    InvalidArgumentError,
    LiftgymError,
    NoReplyError,
    NotFoundError,
    ResourceExhaustedError,
    UnavailableError,
    UnimplementedError,
    VersionMismatchError,
)
from .spec import EnvSpec, ServerInfo
from .vector import LiftgymVectorEnv

__version__ = "0.1.0"
PROTOCOL_VERSION = (PROTOCOL_MAJOR, PROTOCOL_MINOR)

__all__ = [
    "make",
    "make_vec",
    "list_envs",
    "describe_envs",
    "Client",
    "LiftgymEnv",
    "LiftgymVectorEnv",
    "EnvSpec",
    "ServerInfo",
    "spaces",
    "errors",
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
    "DEFAULT_ENDPOINT",
    "DEFAULT_TIMEOUT_S",
    "GYMNASIUM_AVAILABLE",
    "PROTOCOL_VERSION",
    "__version__",
]
