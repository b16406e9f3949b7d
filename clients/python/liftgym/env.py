"""A single remote env with the Gymnasium API."""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import _wire
from ._compat import gymnasium
from ._connection import Connection
from ._proto import pb
from .errors import FailedPreconditionError
from .spec import EnvSpec, spec_from_proto

__all__ = ["LiftgymEnv"]

# Closing waits at most this long for the server: a dead server must not hang shutdown.
CLOSE_TIMEOUT_S = 5.0


class _PlainEnvBase:
    """What gymnasium.Env provides, for when Gymnasium is not installed."""

    metadata: Dict[str, Any] = {"render_modes": []}
    render_mode: Optional[str] = None
    _np_random: Optional[np.random.Generator] = None

    @property
    def np_random(self) -> np.random.Generator:
        """The env's own generator (seeded by reset(seed=...)), for agents that want one."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def unwrapped(self) -> "_PlainEnvBase":
        return self

    def __enter__(self) -> "_PlainEnvBase":
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        self.close()  # type: ignore[attr-defined]
        return False


_EnvBase: Any = gymnasium.Env if gymnasium is not None else _PlainEnvBase


def gymnasium_spec(spec: EnvSpec, endpoint: str) -> Any:
    """A gymnasium EnvSpec for the env, so that wrappers and gymnasium.make(spec) work."""
    try:
        from gymnasium.envs.registration import EnvSpec as GymnasiumEnvSpec

        return GymnasiumEnvSpec(
            id=spec.env_id,
            entry_point="liftgym:make",
            max_episode_steps=spec.max_episode_steps,
            kwargs={"env_id": spec.env_id, "endpoint": endpoint, "options": dict(spec.options)},
        )
    except Exception:  # an id Gymnasium cannot parse, or an older EnvSpec signature
        return None


def env_metadata(spec: EnvSpec) -> Dict[str, Any]:
    """Gymnasium-style metadata: render modes and fps, then the env's own metadata."""
    metadata: Dict[str, Any] = {"render_modes": list(spec.render_modes)}
    if spec.control_period_s > 0:
        metadata["render_fps"] = 1.0 / spec.control_period_s
    metadata.update(spec.metadata)
    return metadata


class LiftgymEnv(_EnvBase):
    """An env living on a liftgym server, used through the Gymnasium API.

    Made by :func:`liftgym.make` or :meth:`liftgym.Client.make`. It subclasses
    ``gymnasium.Env`` when Gymnasium is importable.

    Attributes:
        observation_space, action_space: the env's spaces.
        liftgym_spec: the full :class:`liftgym.EnvSpec` the server sent.
        spec: a ``gymnasium.envs.registration.EnvSpec`` when Gymnasium is importable, else the
            same object as ``liftgym_spec``.
        metadata: ``render_modes``, ``render_fps`` and the env's own metadata entries.
        reward_range: (min, max) reward per step.
        handle: the server's handle of this env.
    """

    def __init__(
        self,
        connection: Connection,
        handle: int,
        spec: "pb.EnvSpec",
        *,
        owns_connection: bool = False,
        seed: Optional[int] = None,
    ) -> None:
        self._connection = connection
        self._owns_connection = owns_connection
        self._closed = False
        self.handle = int(handle)
        self._action_space_wire = pb.Space()
        self._action_space_wire.CopyFrom(spec.action_space)
        self.liftgym_spec = spec_from_proto(spec)
        self.observation_space = self.liftgym_spec.observation_space
        self.action_space = self.liftgym_spec.action_space
        self.metadata = env_metadata(self.liftgym_spec)
        self.render_mode = None
        self.reward_range = self.liftgym_spec.reward_range
        self.spec = (
            gymnasium_spec(self.liftgym_spec, connection.endpoint)
            if gymnasium is not None
            else self.liftgym_spec
        )
        if seed is not None:
            self._np_random = np.random.default_rng(seed)
            self._np_random_seed = seed

    # -- properties --------------------------------------------------------------------------

    @property
    def env_id(self) -> str:
        """The env's id, e.g. "BlockPush-v0"."""
        return self.liftgym_spec.env_id

    @property
    def max_episode_steps(self) -> Optional[int]:
        """The truncation limit, or None."""
        return self.liftgym_spec.max_episode_steps

    @property
    def control_period_s(self) -> float:
        """Simulated seconds one step advances."""
        return self.liftgym_spec.control_period_s

    @property
    def endpoint(self) -> str:
        """The endpoint of the server the env lives on."""
        return self._connection.endpoint

    @property
    def closed(self) -> bool:
        """Whether close() was called."""
        return self._closed

    # -- the Gymnasium API --------------------------------------------------------------------

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Any, Dict[str, Any]]:
        """Starts an episode; returns (observation, info).

        Args:
            seed: reseeds the env's generator; without it the generator continues, so an env
                made with a seed resets reproducibly.
            options: env-specific reset options, e.g. ``{"block_xy": [0.1, 0.0]}`` for
                BlockPush (lists become float64/int64 tensors).
        """
        request = pb.Request()
        reset = request.reset
        reset.handle = self.handle
        if seed is not None:
            reset.seed = _wire.check_seed(seed, "reset seed")
            self._np_random = np.random.default_rng(reset.seed)
            self._np_random_seed = reset.seed
        _wire.dict_to_proto(options, reset.options, "reset.options")
        reply = self._call(request).reset
        return (
            _wire.observation_from_proto(reply.observation, "reset.observation"),
            _wire.dict_from_proto(reply.info, "reset.info"),
        )

    def step(self, action: Any) -> Tuple[Any, float, bool, bool, Dict[str, Any]]:
        """Applies one action; returns (observation, reward, terminated, truncated, info).

        The action is converted to the action space's dtype (an int for Discrete) but never
        clipped: an action outside the space raises :class:`liftgym.InvalidArgumentError` with
        the server's description of the problem, and the episode goes on.
        """
        request = pb.Request()
        step = request.step
        step.handle = self.handle
        _wire.action_to_proto(action, self._action_space_wire, step.action, "action")
        reply = self._call(request).step
        return (
            _wire.observation_from_proto(reply.observation, "step.observation"),
            float(reply.reward),
            bool(reply.terminated),
            bool(reply.truncated),
            _wire.dict_from_proto(reply.info, "step.info"),
        )

    def render(self) -> None:
        """The server renders nothing yet (``render_modes`` is empty): returns None."""
        return None

    def close(self) -> None:
        """Closes the env on the server (and the connection, if this env owns it). Idempotent;
        a server that is gone or has already reaped the env is not an error."""
        if self._closed:
            return
        self._closed = True
        self._connection.release([self.handle], self._owns_connection, CLOSE_TIMEOUT_S)

    def __enter__(self) -> "LiftgymEnv":
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        self.close()
        return False

    def __del__(self) -> None:
        # A finalizer must not block: ask for the close and let the socket flush briefly.
        if getattr(self, "_closed", True):
            return
        self._closed = True
        self._connection.release_nowait([self.handle], self._owns_connection)

    def __repr__(self) -> str:
        state = "closed" if self._closed else f"handle {self.handle}"
        return f"<LiftgymEnv {self.env_id} ({state}) on {self.endpoint}>"

    __str__ = __repr__

    def _call(self, request: "pb.Request") -> "pb.Response":
        if self._closed:
            raise FailedPreconditionError(
                f"{request.WhichOneof('payload')} of a closed env ({self.env_id})", endpoint=self.endpoint
            )
        return self._connection.call(request)
