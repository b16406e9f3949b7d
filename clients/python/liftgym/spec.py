"""Descriptions the server sends: the env spec (liftgym.v1.EnvSpec) and the server's handshake."""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, Optional, Tuple

from . import _wire, spaces
from ._proto import pb

__all__ = ["EnvSpec", "ServerInfo", "spec_from_proto"]


@dataclasses.dataclass(frozen=True)
class EnvSpec:
    """Everything the server says about an env, as made (liftgym.v1.EnvSpec).

    Attributes:
        env_id: the versioned id, "Name-vN".
        description: one line on what the env is.
        observation_space, action_space: Gymnasium spaces (or liftgym.spaces when Gymnasium is
            not importable).
        max_episode_steps: the truncation limit, or None when the env has none.
        control_period_s: simulated (or real) seconds one step advances.
        physics_substeps: physics steps per control step.
        render_modes: the render modes the server offers.
        reward_range: (min, max) reward per step.
        metadata: env-specific facts (workspace bounds, units, meaning of observation entries).
        options: the options the env was made with, defaults filled in.
    """

    env_id: str
    description: str
    observation_space: Any
    action_space: Any
    max_episode_steps: Optional[int]
    control_period_s: float
    physics_substeps: int
    render_modes: Tuple[str, ...]
    reward_range: Tuple[float, float]
    metadata: Dict[str, Any]
    options: Dict[str, Any]
    raw: "pb.EnvSpec" = dataclasses.field(repr=False, compare=False)

    @property
    def id(self) -> str:
        """The env id (Gymnasium's name for it)."""
        return self.env_id


@dataclasses.dataclass(frozen=True)
class ServerInfo:
    """What the server said in the handshake."""

    protocol_version: Tuple[int, int]
    server_version: str
    backend: str
    capabilities: Tuple[str, ...]
    max_message_bytes: int


def spec_from_proto(spec: "pb.EnvSpec") -> EnvSpec:
    """An :class:`EnvSpec` from its wire form."""
    return EnvSpec(
        env_id=spec.env_id,
        description=spec.description,
        observation_space=spaces.from_proto(spec.observation_space, "spec.observation_space"),
        action_space=spaces.from_proto(spec.action_space, "spec.action_space"),
        max_episode_steps=int(spec.max_episode_steps) if spec.max_episode_steps > 0 else None,
        control_period_s=float(spec.control_period_s),
        physics_substeps=int(spec.physics_substeps),
        render_modes=tuple(spec.render_modes),
        reward_range=(float(spec.reward_min), float(spec.reward_max)),
        metadata=_wire.dict_from_proto(spec.metadata, "spec.metadata"),
        options=_wire.dict_from_proto(spec.options, "spec.options"),
        raw=spec,
    )
