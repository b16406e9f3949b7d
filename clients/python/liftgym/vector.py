"""Several remote envs of one id, stepped together with one batch_step message per step."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _wire, spaces
from ._compat import gymnasium
from ._connection import Connection, status_error
from ._proto import pb
from .env import CLOSE_TIMEOUT_S, env_metadata, gymnasium_spec
from .errors import (
    FailedPreconditionError,
    InternalError,
    InvalidArgumentError,
)
from .spec import spec_from_proto

__all__ = ["LiftgymVectorEnv", "SAME_STEP", "DISABLED"]

SAME_STEP = "same_step"
DISABLED = "disabled"


def _autoreset_name(mode: Any) -> str:
    """Normalises "same_step"/"SameStep"/gymnasium.vector.AutoresetMode.SAME_STEP/..."""
    text = str(getattr(mode, "value", mode)).replace("_", "").replace("-", "").lower()
    if text == "samestep":
        return SAME_STEP
    if text == "disabled":
        return DISABLED
    raise InvalidArgumentError(
        f"autoreset_mode = {mode!r} is not supported: the liftgym protocol offers 'same_step' "
        "(the server resets an ended env in the same step) and 'disabled'"
    )


def _gymnasium_autoreset(mode: str) -> Any:
    enum = getattr(gymnasium.vector, "AutoresetMode", None) if gymnasium is not None else None
    if enum is None:
        return mode
    return enum.SAME_STEP if mode == SAME_STEP else enum.DISABLED


class _PlainVectorBase:
    """What gymnasium.vector.VectorEnv provides, for when Gymnasium is not installed."""

    metadata: Dict[str, Any] = {}
    render_mode: Optional[str] = None
    _np_random: Optional[np.random.Generator] = None

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def unwrapped(self) -> "_PlainVectorBase":
        return self


_VectorBase: Any = gymnasium.vector.VectorEnv if gymnasium is not None else _PlainVectorBase


def stack_observations(observations: Sequence[Any]) -> Any:
    """Stacks per-env observations: arrays along a new first axis, dicts key by key."""
    first = observations[0]
    if isinstance(first, dict):
        return {key: stack_observations([o[key] for o in observations]) for key in first}
    return np.stack([np.asarray(o) for o in observations])


def _empty_batch(value: Any, n: int) -> np.ndarray:
    if isinstance(value, (bool, np.bool_)):
        return np.zeros(n, dtype=bool)
    if isinstance(value, (int, np.integer)):
        return np.zeros(n, dtype=np.int64)
    if isinstance(value, (float, np.floating)):
        return np.zeros(n, dtype=np.float64)
    if isinstance(value, np.ndarray):
        return np.zeros((n,) + value.shape, dtype=value.dtype)
    return np.full(n, None, dtype=object)


def _fits(array: np.ndarray, value: Any) -> bool:
    if array.dtype == object:
        return True
    if not isinstance(value, (bool, int, float, np.generic, np.ndarray)):
        return False
    value = np.asarray(value)
    return value.shape == array.shape[1:] and np.can_cast(value.dtype, array.dtype, casting="safe")


def add_info(batched: Dict[str, Any], info: Dict[str, Any], index: int, n: int) -> Dict[str, Any]:
    """Adds env ``index``'s info to the batched infos, Gymnasium vector style: each key maps to
    an array over envs (nested dicts stay dicts) and ``"_" + key`` to a bool mask of the envs
    that reported it. Values of differing types or shapes fall back to an object array."""
    for key, value in info.items():
        if isinstance(value, dict):
            inner = batched.get(key)
            batched[key] = add_info(inner if isinstance(inner, dict) else {}, value, index, n)
        else:
            array = batched.get(key)
            if not isinstance(array, np.ndarray):
                array = _empty_batch(value, n)
            if not _fits(array, value):
                widened = np.full(n, None, dtype=object)
                for i in range(n):
                    widened[i] = array[i]
                array = widened
            array[index] = value
            batched[key] = array
        mask = batched.get("_" + key)
        if not isinstance(mask, np.ndarray):
            mask = np.zeros(n, dtype=bool)
        mask[index] = True
        batched["_" + key] = mask
    return batched


class LiftgymVectorEnv(_VectorBase):
    """``num_envs`` envs of one id on one server, stepped in one message per step.

    Made by :func:`liftgym.make_vec` or :meth:`liftgym.Client.make_vec`. Gymnasium vector style:
    observations, rewards, terminations and truncations come stacked along a first axis of
    length ``num_envs``; infos are a dict of arrays with ``"_key"`` masks (see
    :func:`add_info`). It subclasses ``gymnasium.vector.VectorEnv`` when Gymnasium is importable.

    Autoreset (``autoreset_mode``):
        ``"same_step"`` (default): when env i's episode ends, the server resets it within the
        same step. The step returns the new episode's first observation for env i, and its info
        carries ``final_obs`` and ``final_info`` of the episode that ended (batched:
        ``infos["final_obs"][i]`` where ``infos["_final_obs"][i]`` is True).
        ``"disabled"``: an ended env must be reset with
        ``reset(options={"reset_mask": mask})`` before it is stepped again.

    Attributes:
        num_envs, single_observation_space, single_action_space, observation_space (batched),
        action_space (batched), liftgym_spec, handles, metadata (with ``autoreset_mode``).
    """

    def __init__(
        self,
        connection: Connection,
        handles: Sequence[int],
        spec: "pb.EnvSpec",
        *,
        autoreset_mode: Any = SAME_STEP,
        owns_connection: bool = False,
    ) -> None:
        self._connection = connection
        self._owns_connection = owns_connection
        self._closed = False
        self.closed = False
        self.handles: Tuple[int, ...] = tuple(int(h) for h in handles)
        self.num_envs = len(self.handles)
        self.autoreset_mode = _autoreset_name(autoreset_mode)
        self._action_space_wire = pb.Space()
        self._action_space_wire.CopyFrom(spec.action_space)
        self.liftgym_spec = spec_from_proto(spec)
        self.single_observation_space = self.liftgym_spec.observation_space
        self.single_action_space = self.liftgym_spec.action_space
        self.observation_space = spaces.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = spaces.batch_space(self.single_action_space, self.num_envs)
        self.metadata = env_metadata(self.liftgym_spec)
        self.metadata["autoreset_mode"] = _gymnasium_autoreset(self.autoreset_mode)
        self.render_mode = None
        self.spec = (
            gymnasium_spec(self.liftgym_spec, connection.endpoint)
            if gymnasium is not None
            else self.liftgym_spec
        )
        self._last_observations: List[Any] = [None] * self.num_envs

    @property
    def endpoint(self) -> str:
        """The endpoint of the server the envs live on."""
        return self._connection.endpoint

    # -- the Gymnasium vector API -------------------------------------------------------------

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[Any, Dict[str, Any]]:
        """Resets the envs in one batch_reset message; returns (stacked observations, infos).

        Args:
            seed: an int seeds env i with seed + i; a list gives one seed (or None) per env.
            options: reset options sent to every env. The key ``"reset_mask"`` (a bool per
                env) is the client's own: only the envs it marks are reset, the others keep
                their last observation in the result.
        """
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.num_envs,):
            raise InvalidArgumentError(
                f"reset_mask has shape {mask.shape}; expected ({self.num_envs},), one bool per env"
            )
        seeds = self._seeds(seed)
        if isinstance(seed, (int, np.integer)):
            self._np_random = np.random.default_rng(int(seed))
        request = pb.Request()
        indices = [i for i in range(self.num_envs) if mask[i]]
        for i in indices:
            item = request.batch_reset.resets.add()
            item.handle = self.handles[i]
            if seeds[i] is not None:
                item.seed = seeds[i]
            _wire.dict_to_proto(options, item.options, "reset.options")
        request.batch_reset.SetInParent()  # an empty batch is still a batch_reset call
        reply = self._call(request).batch_reset
        if len(reply.items) != len(indices):
            raise InternalError(
                f"batch_reset reply has {len(reply.items)} items for {len(indices)} envs",
                endpoint=self.endpoint,
            )
        infos: Dict[str, Any] = {}
        for i, item in zip(indices, reply.items):
            if item.status.code != pb.OK:
                raise status_error(item.status, call="batch_reset", endpoint=self.endpoint, env_index=i)
            self._last_observations[i] = _wire.observation_from_proto(
                item.result.observation, f"batch_reset.items[{i}].observation"
            )
            info = _wire.dict_from_proto(item.result.info, f"batch_reset.items[{i}].info")
            add_info(infos, info, i, self.num_envs)
        if any(o is None for o in self._last_observations):
            raise FailedPreconditionError(
                "reset_mask left envs that were never reset: reset them all first", endpoint=self.endpoint
            )
        return stack_observations(self._last_observations), infos

    def step(self, actions: Any) -> Tuple[Any, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """Steps every env in one batch_step message.

        Args:
            actions: a batch with a first axis of length num_envs (an array, or a list of
                per-env actions; for Dict action spaces a dict of batches).

        Returns:
            (observations, rewards, terminations, truncations, infos), stacked over envs.

        Raises:
            LiftgymError: the first env whose step failed, with ``env_index`` set. The other
                envs of the batch did step.
        """
        per_env = self._split_actions(actions, self._action_space_wire, "actions")
        request = pb.Request()
        batch = request.batch_step
        batch.autoreset = pb.SAME_STEP if self.autoreset_mode == SAME_STEP else pb.DISABLED
        for i, (handle, action) in enumerate(zip(self.handles, per_env)):
            item = batch.steps.add()
            item.handle = handle
            _wire.action_to_proto(action, self._action_space_wire, item.action, f"actions[{i}]")
        reply = self._call(request).batch_step
        if len(reply.items) != self.num_envs:
            raise InternalError(
                f"batch_step reply has {len(reply.items)} items for {self.num_envs} envs",
                endpoint=self.endpoint,
            )
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terminations = np.zeros(self.num_envs, dtype=bool)
        truncations = np.zeros(self.num_envs, dtype=bool)
        infos: Dict[str, Any] = {}
        error = None
        for i, item in enumerate(reply.items):
            if item.status.code != pb.OK:
                error = error or status_error(item.status, call="batch_step", endpoint=self.endpoint, env_index=i)
                continue
            result = item.result
            self._last_observations[i] = _wire.observation_from_proto(
                result.observation, f"batch_step.items[{i}].observation"
            )
            rewards[i] = result.reward
            terminations[i] = result.terminated
            truncations[i] = result.truncated
            add_info(infos, _wire.dict_from_proto(result.info, f"batch_step.items[{i}].info"), i, self.num_envs)
        if error is not None:
            raise error
        return stack_observations(self._last_observations), rewards, terminations, truncations, infos

    def render(self) -> None:
        """The server renders nothing yet: returns None."""
        return None

    def close(self, **kwargs: Any) -> None:
        """Closes every env on the server (and the connection, if owned). Idempotent."""
        if self._closed:
            return
        self._closed = True
        self.closed = True
        self._connection.release(self.handles, self._owns_connection, CLOSE_TIMEOUT_S)

    def __enter__(self) -> "LiftgymVectorEnv":
        return self

    def __exit__(self, *exc_info: Any) -> bool:
        self.close()
        return False

    def __del__(self) -> None:
        if getattr(self, "_closed", True):
            return
        self._closed = True
        self._connection.release_nowait(self.handles, self._owns_connection)

    def __repr__(self) -> str:
        return f"LiftgymVectorEnv({self.liftgym_spec.env_id}, num_envs={self.num_envs}) on {self.endpoint}"

    # -- helpers ------------------------------------------------------------------------------

    def _call(self, request: "pb.Request") -> "pb.Response":
        if self._closed:
            raise FailedPreconditionError(
                f"{request.WhichOneof('payload')} of a closed vector env", endpoint=self.endpoint
            )
        return self._connection.call(request)

    def _seeds(self, seed: Any) -> List[Optional[int]]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            base = _wire.check_seed(seed, "reset seed")
            return [_wire.check_seed(base + i, f"reset seed + {i}") for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise InvalidArgumentError(f"reset got {len(seeds)} seeds for {self.num_envs} envs")
        return [None if s is None else _wire.check_seed(s, f"reset seed[{i}]") for i, s in enumerate(seeds)]

    def _split_actions(self, actions: Any, space: "pb.Space", path: str) -> List[Any]:
        """One action per env from a batch."""
        n = self.num_envs
        if space.WhichOneof("kind") == "dict":
            if not isinstance(actions, Mapping):
                raise InvalidArgumentError(
                    f"{path}: expected a dict of batched actions, got a {type(actions).__name__}"
                )
            subspaces = dict(zip(space.dict.keys, space.dict.spaces))
            columns = {
                key: self._split_actions(value, subspaces.get(key, pb.Space()), f"{path}.{key}")
                for key, value in actions.items()
            }
            return [{key: column[i] for key, column in columns.items()} for i in range(n)]
        if isinstance(actions, (list, tuple)):
            if len(actions) != n:
                raise InvalidArgumentError(f"{path}: got {len(actions)} actions for {n} envs")
            return list(actions)
        array = np.asarray(actions)
        if array.ndim == 0 or array.shape[0] != n:
            raise InvalidArgumentError(
                f"{path}: expected a batch of {n} actions (first axis of length {n}), got shape "
                f"{array.shape}"
            )
        return list(array)
