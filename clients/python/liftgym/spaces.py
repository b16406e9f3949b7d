"""Observation and action spaces.

The server describes each env's spaces in liftgym.v1 terms (Box, Discrete, MultiDiscrete,
MultiBinary, Dict). :func:`from_proto` turns them into ``gymnasium.spaces`` objects when Gymnasium
is importable, and into the equivalent classes below otherwise. The classes here follow
Gymnasium's interface (``shape``, ``dtype``, ``seed()``, ``sample()``, ``contains()`` and ``in``,
``low``/``high`` for Box, ``n``/``start`` for Discrete, ...) so that code written for one runs
with the other.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Dict as DictT, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _wire
from ._compat import gymnasium
from ._proto import pb
from .errors import InternalError

__all__ = [
    "Space",
    "Box",
    "Discrete",
    "MultiDiscrete",
    "MultiBinary",
    "Dict",
    "from_proto",
    "batch_space",
]

SeedLike = Optional[Union[int, np.random.Generator]]


class Space:
    """Base class: a set of values with a shape, a dtype and a seedable sampler."""

    def __init__(self, shape: Optional[Sequence[int]], dtype: Any, seed: SeedLike = None) -> None:
        self._shape = None if shape is None else tuple(int(d) for d in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            if isinstance(seed, np.random.Generator):
                self._np_random = seed
            else:
                self.seed(seed)

    @property
    def shape(self) -> Optional[Tuple[int, ...]]:
        """The shape of the space's values (None for Dict)."""
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        """The generator ``sample()`` draws from; seeded with fresh entropy on first use."""
        if self._np_random is None:
            self.seed()
        return self._np_random  # type: ignore[return-value]

    def seed(self, seed: Optional[int] = None) -> List[int]:
        """Seeds the sampler; returns the seeds used (a fresh one is drawn when seed is None)."""
        if seed is None:
            seed = int(np.random.SeedSequence().entropy % (2**63))
        self._np_random = np.random.default_rng(int(seed))
        return [int(seed)]

    def sample(self) -> Any:
        """A random element of the space."""
        raise NotImplementedError

    def contains(self, x: Any) -> bool:
        """Whether x is an element of the space."""
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)


def _integer_bounds(bounds: np.ndarray, dtype: np.dtype) -> np.ndarray:
    # Integer boxes store infinite bounds as the dtype's extremes, as Gymnasium does.
    info = np.iinfo(dtype)
    return np.clip(np.nan_to_num(bounds, neginf=info.min, posinf=info.max), info.min, info.max)


class Box(Space):
    """A box in R^n (or Z^n for integer dtypes): every element lies in [low, high], inclusive.

    ``low`` and ``high`` are per element (arrays of the space's shape and dtype); infinite bounds
    are allowed for float dtypes.
    """

    def __init__(
        self,
        low: Any,
        high: Any,
        shape: Optional[Sequence[int]] = None,
        dtype: Any = np.float32,
        seed: SeedLike = None,
    ) -> None:
        dtype = np.dtype(dtype)
        low64 = np.asarray(low, dtype=np.float64)
        high64 = np.asarray(high, dtype=np.float64)
        if shape is None:
            shape = np.broadcast_shapes(low64.shape, high64.shape)
        shape = tuple(int(d) for d in shape)
        low64 = np.broadcast_to(low64, shape).copy()
        high64 = np.broadcast_to(high64, shape).copy()
        if np.any(np.isnan(low64)) or np.any(np.isnan(high64)):
            raise ValueError("Box bounds must not be NaN")
        if np.any(low64 > high64):
            raise ValueError(f"Box low {low64} is above high {high64} somewhere")
        if dtype.kind == "f":
            self.bounded_below = np.isfinite(low64)
            self.bounded_above = np.isfinite(high64)
            self.low = low64.astype(dtype)
            self.high = high64.astype(dtype)
        elif dtype.kind in "iu":
            self.bounded_below = np.ones(shape, dtype=bool)
            self.bounded_above = np.ones(shape, dtype=bool)
            self.low = _integer_bounds(low64, dtype).astype(dtype)
            self.high = _integer_bounds(high64, dtype).astype(dtype)
        elif dtype.kind == "b":
            self.bounded_below = np.ones(shape, dtype=bool)
            self.bounded_above = np.ones(shape, dtype=bool)
            self.low = np.clip(low64, 0, 1).astype(dtype)
            self.high = np.clip(high64, 0, 1).astype(dtype)
        else:
            raise ValueError(f"Box dtype must be a float, integer or bool type, got {dtype}")
        super().__init__(shape, dtype, seed)

    @property
    def shape(self) -> Tuple[int, ...]:
        return self._shape  # type: ignore[return-value]

    def is_bounded(self, manner: str = "both") -> bool:
        """Whether the box is bounded: ``"both"``, ``"below"`` or ``"above"``."""
        below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError(f"manner must be 'both', 'below' or 'above', got {manner!r}")

    def sample(self) -> np.ndarray:
        """Uniform where bounded on both sides, exponential where bounded on one side, normal
        where unbounded; integer boxes draw uniformly among the integers in [low, high]."""
        rng = self.np_random
        if self.dtype.kind in "iub":
            return rng.integers(self.low, self.high, size=self.shape, dtype=self.dtype, endpoint=True)
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        out = np.empty(self.shape, dtype=np.float64)
        both = self.bounded_below & self.bounded_above
        below_only = self.bounded_below & ~self.bounded_above
        above_only = ~self.bounded_below & self.bounded_above
        neither = ~self.bounded_below & ~self.bounded_above
        out[both] = rng.uniform(low[both], high[both])
        out[below_only] = low[below_only] + rng.exponential(size=int(below_only.sum()))
        out[above_only] = high[above_only] - rng.exponential(size=int(above_only.sum()))
        out[neither] = rng.normal(size=int(neither.sum()))
        # Rounding to a narrower dtype can land past a bound: keep samples inside.
        return np.clip(out.astype(self.dtype), self.low, self.high)

    def contains(self, x: Any) -> bool:
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        return bool(
            np.can_cast(x.dtype, self.dtype)
            and x.shape == self.shape
            and np.all(x >= self.low)
            and np.all(x <= self.high)
        )

    def __eq__(self, other: Any) -> bool:
        return (
            isinstance(other, Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and np.array_equal(self.low, other.low)
            and np.array_equal(self.high, other.high)
        )

    def __repr__(self) -> str:
        return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"


class Discrete(Space):
    """The integers start, start + 1, ..., start + n - 1."""

    def __init__(self, n: int, seed: SeedLike = None, start: int = 0) -> None:
        if int(n) <= 0:
            raise ValueError(f"Discrete n must be positive, got {n}")
        self.n = np.int64(n)
        self.start = np.int64(start)
        super().__init__((), np.int64, seed)

    @property
    def shape(self) -> Tuple[int, ...]:
        return ()

    def sample(self) -> np.int64:
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x: Any) -> bool:
        if isinstance(x, (int, np.integer)):
            value = int(x)
        elif isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
            value = int(x)
        else:
            return False
        return bool(self.start <= value < self.start + self.n)

    def __eq__(self, other: Any) -> bool:
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start

    def __repr__(self) -> str:
        return f"Discrete({self.n}, start={self.start})" if self.start else f"Discrete({self.n})"


class MultiDiscrete(Space):
    """Arrays whose element i takes the values start[i] .. start[i] + nvec[i] - 1."""

    def __init__(
        self,
        nvec: Any,
        dtype: Any = np.int64,
        seed: SeedLike = None,
        start: Optional[Any] = None,
    ) -> None:
        dtype = np.dtype(dtype)
        if dtype.kind not in "iu":
            raise ValueError(f"MultiDiscrete dtype must be an integer type, got {dtype}")
        self.nvec = np.array(nvec, dtype=dtype)
        self.start = np.zeros_like(self.nvec) if start is None else np.array(start, dtype=dtype)
        if self.start.shape != self.nvec.shape:
            raise ValueError("MultiDiscrete start and nvec must have the same shape")
        if np.any(self.nvec <= 0):
            raise ValueError(f"MultiDiscrete nvec must be positive, got {self.nvec}")
        super().__init__(self.nvec.shape, dtype, seed)

    @property
    def shape(self) -> Tuple[int, ...]:
        return self._shape  # type: ignore[return-value]

    def sample(self) -> np.ndarray:
        offsets = self.np_random.integers(0, self.nvec.astype(np.int64), size=self.shape)
        return (self.start.astype(np.int64) + offsets).astype(self.dtype)

    def contains(self, x: Any) -> bool:
        if isinstance(x, (list, tuple)):
            x = np.array(x)
        return bool(
            isinstance(x, np.ndarray)
            and x.shape == self.shape
            and np.can_cast(x.dtype, self.dtype)
            and np.all(x >= self.start)
            and np.all(x - self.start < self.nvec)
        )

    def __eq__(self, other: Any) -> bool:
        return (
            isinstance(other, MultiDiscrete)
            and self.dtype == other.dtype
            and np.array_equal(self.nvec, other.nvec)
            and np.array_equal(self.start, other.start)
        )

    def __repr__(self) -> str:
        if np.any(self.start != 0):
            return f"MultiDiscrete({self.nvec}, start={self.start})"
        return f"MultiDiscrete({self.nvec})"


class MultiBinary(Space):
    """int8 arrays of a given shape whose elements are 0 or 1."""

    def __init__(self, n: Union[int, Sequence[int]], seed: SeedLike = None) -> None:
        shape = (int(n),) if isinstance(n, (int, np.integer)) else tuple(int(d) for d in n)
        if any(d < 0 for d in shape):
            raise ValueError(f"MultiBinary shape must not be negative, got {shape}")
        self.n = n
        super().__init__(shape, np.int8, seed)

    @property
    def shape(self) -> Tuple[int, ...]:
        return self._shape  # type: ignore[return-value]

    def sample(self) -> np.ndarray:
        return self.np_random.integers(0, 2, size=self.shape, dtype=np.int8)

    def contains(self, x: Any) -> bool:
        if isinstance(x, (list, tuple)):
            x = np.array(x)
        return bool(
            isinstance(x, np.ndarray)
            and x.shape == self.shape
            and x.dtype.kind in "biu"
            and np.all((x == 0) | (x == 1))
        )

    def __eq__(self, other: Any) -> bool:
        return isinstance(other, MultiBinary) and self.shape == other.shape

    def __repr__(self) -> str:
        return f"MultiBinary({self.shape})"


class Dict(Space, Mapping):
    """Named subspaces; elements are dicts with exactly those keys."""

    def __init__(self, spaces: Any = None, seed: SeedLike = None, **spaces_kwargs: Space) -> None:
        entries = dict(spaces.items() if isinstance(spaces, Mapping) else (spaces or []))
        entries.update(spaces_kwargs)
        for key, space in entries.items():
            if not isinstance(space, Space):
                raise TypeError(f"Dict subspace {key!r} is a {type(space).__name__}, not a Space")
        self.spaces: DictT[str, Space] = entries
        super().__init__(None, None, None)
        if isinstance(seed, int):
            self.seed(seed)

    def seed(self, seed: Optional[int] = None) -> List[int]:
        """Seeds every subspace from one seed; returns [seed] followed by the subspaces' seeds."""
        used = super().seed(seed)
        for space in self.spaces.values():
            used += space.seed(int(self.np_random.integers(2**62)))
        return used

    def sample(self) -> DictT[str, Any]:
        return {key: space.sample() for key, space in self.spaces.items()}

    def contains(self, x: Any) -> bool:
        return (
            isinstance(x, Mapping)
            and set(x.keys()) == set(self.spaces)
            and all(space.contains(x[key]) for key, space in self.spaces.items())
        )

    def __getitem__(self, key: str) -> Space:
        return self.spaces[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.spaces)

    def __len__(self) -> int:
        return len(self.spaces)

    def __eq__(self, other: Any) -> bool:
        return isinstance(other, Dict) and self.spaces == other.spaces

    def __repr__(self) -> str:
        return "Dict(" + ", ".join(f"{k!r}: {s}" for k, s in self.spaces.items()) + ")"


class _OwnClasses:
    Box = Box
    Discrete = Discrete
    MultiDiscrete = MultiDiscrete
    MultiBinary = MultiBinary
    Dict = Dict


_OWN_CLASSES = _OwnClasses()


def from_proto(space: "pb.Space", path: str = "space", use_gymnasium: Optional[bool] = None) -> Any:
    """The space object for a wire ``Space``: Gymnasium's when importable (or when
    ``use_gymnasium`` says so), else liftgym's own."""
    if use_gymnasium is None:
        use_gymnasium = gymnasium is not None
    classes = gymnasium.spaces if use_gymnasium and gymnasium is not None else _OWN_CLASSES
    kind = space.WhichOneof("kind")
    if kind == "box":
        b = space.box
        dtype = _wire.numpy_dtype(b.dtype)
        shape = tuple(int(d) for d in b.shape)
        count = int(np.prod(shape, dtype=np.int64))
        if len(b.low) != count or len(b.high) != count:
            raise InternalError(f"{path}: Box of shape {list(shape)} came with {len(b.low)} lows "
                                f"and {len(b.high)} highs")
        low = np.array(b.low, dtype=np.float64).reshape(shape)
        high = np.array(b.high, dtype=np.float64).reshape(shape)
        if dtype.kind in "iu":
            low, high = _integer_bounds(low, dtype), _integer_bounds(high, dtype)
        # Bounds of the space's own dtype: float32 bounds are float32 on the server too.
        return classes.Box(low=low.astype(dtype), high=high.astype(dtype), shape=shape, dtype=dtype)
    if kind == "discrete":
        return classes.Discrete(int(space.discrete.n), start=int(space.discrete.start))
    if kind == "multi_discrete":
        m = space.multi_discrete
        dtype = _wire.numpy_dtype(m.dtype)
        # Pass start only when some is non-zero: older Gymnasium versions lack the argument.
        extra = {"start": np.array(m.start, dtype=dtype)} if any(m.start) else {}
        return classes.MultiDiscrete(np.array(m.nvec, dtype=dtype), dtype=dtype, **extra)
    if kind == "multi_binary":
        shape = [int(d) for d in space.multi_binary.shape]
        return classes.MultiBinary(shape[0] if len(shape) == 1 else shape)
    if kind == "dict":
        d = space.dict
        if len(d.keys) != len(d.spaces):
            raise InternalError(f"{path}: Dict space has {len(d.keys)} keys and {len(d.spaces)} spaces")
        return classes.Dict(
            {key: from_proto(s, f"{path}.{key}", use_gymnasium) for key, s in zip(d.keys, d.spaces)}
        )
    raise InternalError(f"{path}: the server sent a space without a kind")


def batch_space(space: Any, n: int) -> Any:
    """The space of n stacked elements of ``space`` (a vector env's batched space)."""
    if gymnasium is not None and not isinstance(space, Space):
        from gymnasium.vector.utils import batch_space as gymnasium_batch_space

        return gymnasium_batch_space(space, n)
    if isinstance(space, Box):
        reps = (n,) + (1,) * len(space.shape)
        return Box(np.tile(space.low, reps), np.tile(space.high, reps), dtype=space.dtype)
    if isinstance(space, Discrete):
        return MultiDiscrete(np.full(n, space.n), dtype=np.int64, start=np.full(n, space.start))
    if isinstance(space, MultiDiscrete):
        reps = (n,) + (1,) * space.nvec.ndim
        return MultiDiscrete(np.tile(space.nvec, reps), dtype=space.dtype, start=np.tile(space.start, reps))
    if isinstance(space, MultiBinary):
        return MultiBinary((n,) + space.shape)
    if isinstance(space, Dict):
        return Dict({key: batch_space(s, n) for key, s in space.spaces.items()})
    raise TypeError(f"cannot batch a {type(space).__name__}")
