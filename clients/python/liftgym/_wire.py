"""Conversions between Python/NumPy values and liftgym.v1 wire messages.

Tensors travel as row-major little-endian bytes of an exact dtype (liftgym.proto, ``Tensor``).
Scalars travel as ``Value.number`` (float), ``Value.integer`` (int), ``Value.flag`` (bool) and
``Value.text`` (str); dicts as ``Dict`` with keys in order.

Actions are converted according to the action space: to the space's dtype for tensor spaces, to
an integer for Discrete. The conversion never clips or rounds: a value that cannot be converted
exactly is refused here, and a value that converts but lies outside the space is sent as it is so
that the server names the problem (shape, NaN, bound) in its error.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Callable, Dict, Optional

import numpy as np

from ._proto import pb
from .errors import InternalError, InvalidArgumentError

# Wire dtype -> NumPy dtype, little-endian as the wire is.
_WIRE_TO_NUMPY: Dict[int, np.dtype] = {
    pb.FLOAT32: np.dtype("<f4"),
    pb.FLOAT64: np.dtype("<f8"),
    pb.INT8: np.dtype("i1"),
    pb.INT16: np.dtype("<i2"),
    pb.INT32: np.dtype("<i4"),
    pb.INT64: np.dtype("<i8"),
    pb.UINT8: np.dtype("u1"),
    pb.UINT16: np.dtype("<u2"),
    pb.UINT32: np.dtype("<u4"),
    pb.UINT64: np.dtype("<u8"),
    pb.BOOL: np.dtype("?"),
}

# (kind, itemsize) -> wire dtype; byte order is normalised before sending.
_NUMPY_TO_WIRE: Dict[tuple, int] = {(dt.kind, dt.itemsize): code for code, dt in _WIRE_TO_NUMPY.items()}

_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1
_UINT64_MAX = 2**64 - 1


def numpy_dtype(wire_dtype: int) -> np.dtype:
    """The native-byte-order NumPy dtype of a wire dtype code."""
    dt = _WIRE_TO_NUMPY.get(wire_dtype)
    if dt is None:
        raise InternalError(f"the server sent unknown dtype code {wire_dtype}")
    return dt.newbyteorder("=")


def wire_dtype(dtype: Any, path: str = "value") -> int:
    """The wire dtype code of a NumPy dtype; InvalidArgumentError for dtypes the wire lacks."""
    dt = np.dtype(dtype)
    code = _NUMPY_TO_WIRE.get((dt.kind, dt.itemsize))
    if code is None:
        raise InvalidArgumentError(
            f"{path}: dtype {dt} cannot be sent; the wire carries float32/64, (u)int8-64 and bool"
        )
    return code


# ---------------------------------------------------------------------------------------------
# Tensors


def tensor_to_proto(array: np.ndarray, out: "pb.Tensor", path: str = "value") -> None:
    """Fills ``out`` with ``array`` (any byte order or memory layout)."""
    code = wire_dtype(array.dtype, path)
    little = np.ascontiguousarray(array).astype(_WIRE_TO_NUMPY[code], copy=False)
    out.dtype = code
    out.shape[:] = [int(d) for d in array.shape]
    out.data = little.tobytes()


def tensor_from_proto(tensor: "pb.Tensor", path: str = "value") -> np.ndarray:
    """A fresh, writable, native-byte-order array holding the tensor."""
    wire = _WIRE_TO_NUMPY.get(tensor.dtype)
    if wire is None:
        raise InternalError(f"{path}: the server sent unknown dtype code {tensor.dtype}")
    shape = tuple(int(d) for d in tensor.shape)
    if any(d < 0 for d in shape):
        raise InternalError(f"{path}: the server sent a tensor of negative shape {list(shape)}")
    count = math.prod(shape)
    if len(tensor.data) != count * wire.itemsize:
        raise InternalError(
            f"{path}: tensor data has {len(tensor.data)} bytes but {wire}{list(shape)} needs "
            f"{count * wire.itemsize}"
        )
    if wire.kind == "b":
        # Read bytes, not bools, so that a stray byte other than 0/1 still means True.
        return np.frombuffer(tensor.data, dtype=np.uint8, count=count).reshape(shape) != 0
    flat = np.frombuffer(tensor.data, dtype=wire, count=count)
    return flat.reshape(shape).astype(wire.newbyteorder("="))  # astype copies: writable


# ---------------------------------------------------------------------------------------------
# Generic values (options, info)


def _check_int64(value: int, path: str) -> int:
    if not _INT64_MIN <= value <= _INT64_MAX:
        raise InvalidArgumentError(f"{path} = {value} does not fit in a 64-bit signed integer")
    return value


def _numeric_array(obj: Any, path: str) -> np.ndarray:
    try:
        array = np.asarray(obj)
    except (TypeError, ValueError) as error:
        raise InvalidArgumentError(f"{path}: cannot convert {type(obj).__name__} to an array: {error}")
    if array.dtype.kind not in "biuf":
        raise InvalidArgumentError(
            f"{path}: expected numbers or bools, got a {type(obj).__name__} of dtype {array.dtype}"
        )
    return array


def value_to_proto(obj: Any, out: "pb.Value", path: str = "value") -> None:
    """Fills ``out`` from a Python value: bool -> flag, int -> integer, float -> number,
    str -> text, mapping -> dict, ndarray/list/tuple -> tensor, None -> unset."""
    if obj is None:
        out.Clear()
    elif isinstance(obj, (bool, np.bool_)):
        out.flag = bool(obj)
    elif isinstance(obj, (int, np.integer)):
        out.integer = _check_int64(int(obj), path)
    elif isinstance(obj, (float, np.floating)):
        out.number = float(obj)
    elif isinstance(obj, str):
        out.text = obj
    elif isinstance(obj, Mapping):
        dict_to_proto(obj, out.dict, path)
    elif isinstance(obj, (np.ndarray, list, tuple)):
        tensor_to_proto(_numeric_array(obj, path), out.tensor, path)
    else:
        raise InvalidArgumentError(f"{path}: cannot send a value of type {type(obj).__name__}")


def dict_to_proto(mapping: Optional[Mapping], out: "pb.Dict", path: str = "dict") -> None:
    """Fills ``out`` from a mapping with str keys (None leaves it empty)."""
    out.Clear()
    if mapping is None:
        return
    if not isinstance(mapping, Mapping):
        raise InvalidArgumentError(f"{path}: expected a dict, got a {type(mapping).__name__}")
    for key, value in mapping.items():
        if not isinstance(key, str):
            raise InvalidArgumentError(f"{path}: keys must be str, got {key!r}")
        out.keys.append(key)
        value_to_proto(value, out.values.add(), f"{path}.{key}")


def value_from_proto(value: "pb.Value", path: str = "value", integer: Callable[[int], Any] = int) -> Any:
    """The Python form of a wire value; ``integer`` builds integers (int for info, np.int64 for
    observations, as Gymnasium's Discrete does)."""
    kind = value.WhichOneof("kind")
    if kind == "tensor":
        return tensor_from_proto(value.tensor, path)
    if kind == "dict":
        return dict_from_proto(value.dict, path, integer)
    if kind == "number":
        return float(value.number)
    if kind == "integer":
        return integer(value.integer)
    if kind == "flag":
        return bool(value.flag)
    if kind == "text":
        return str(value.text)
    return None


def dict_from_proto(d: "pb.Dict", path: str = "dict", integer: Callable[[int], Any] = int) -> Dict[str, Any]:
    """A dict (in the wire's key order) from a wire Dict."""
    if len(d.keys) != len(d.values):
        raise InternalError(f"{path}: has {len(d.keys)} keys but {len(d.values)} values")
    return {key: value_from_proto(v, f"{path}.{key}", integer) for key, v in zip(d.keys, d.values)}


def observation_from_proto(value: "pb.Value", path: str = "observation") -> Any:
    """An observation: arrays for tensors, np.int64 for Discrete, dicts for Dict spaces."""
    return value_from_proto(value, path, integer=np.int64)


# ---------------------------------------------------------------------------------------------
# Actions


def _array_of_dtype(action: Any, dtype: np.dtype, path: str) -> np.ndarray:
    """``action`` as an array of ``dtype``, refusing conversions that would change a value."""
    source = _numeric_array(action, path)
    if dtype.kind in "iub" and source.dtype.kind == "f":
        if not np.all(np.isfinite(source)) or np.any(source != np.trunc(source)):
            raise InvalidArgumentError(
                f"{path}: the space's dtype is {dtype} but the action holds non-integer values "
                f"{source.tolist()}"
            )
    if dtype.kind in "iu" and source.size and source.dtype.kind in "iuf":
        info = np.iinfo(dtype)
        low, high = source.min(), source.max()
        if low < info.min or high > info.max:
            raise InvalidArgumentError(
                f"{path}: values {source.tolist()} do not fit in the space's dtype {dtype}"
            )
    if dtype.kind == "b" and source.dtype.kind != "b" and np.any((source != 0) & (source != 1)):
        raise InvalidArgumentError(f"{path}: values {source.tolist()} are not bools (0 or 1)")
    if dtype.kind == "f" and source.dtype.kind == "f" and source.dtype.itemsize > dtype.itemsize:
        finite = source[np.isfinite(source)]
        if finite.size and np.max(np.abs(finite)) > np.finfo(dtype).max:
            raise InvalidArgumentError(
                f"{path}: values {source.tolist()} overflow the space's dtype {dtype}"
            )
    return source.astype(dtype, copy=False)


def action_to_proto(action: Any, space: "pb.Space", out: "pb.Value", path: str = "action") -> None:
    """Fills ``out`` with ``action`` converted for the (wire) action space ``space``."""
    kind = space.WhichOneof("kind")
    if kind == "box":
        tensor_to_proto(_array_of_dtype(action, numpy_dtype(space.box.dtype), path), out.tensor, path)
    elif kind == "multi_discrete":
        dtype = numpy_dtype(space.multi_discrete.dtype)
        tensor_to_proto(_array_of_dtype(action, dtype, path), out.tensor, path)
    elif kind == "multi_binary":
        tensor_to_proto(_array_of_dtype(action, np.dtype(np.int8), path), out.tensor, path)
    elif kind == "discrete":
        if isinstance(action, (int, np.integer)):
            out.integer = _check_int64(int(action), path)
        elif isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iub":
            out.integer = _check_int64(int(action), path)
        else:
            # Floats, arrays of other shapes, ...: sent as they are so the server names the problem.
            value_to_proto(action, out, path)
    elif kind == "dict":
        if not isinstance(action, Mapping):
            raise InvalidArgumentError(
                f"{path}: expected a dict for a Dict action space, got a {type(action).__name__}"
            )
        subspaces = dict(zip(space.dict.keys, space.dict.spaces))
        d = out.dict
        # Keys the space knows come first, in its order; unknown ones follow so that the server
        # can name them.
        for key in list(space.dict.keys) + [k for k in action if k not in subspaces]:
            if key not in action:
                continue
            d.keys.append(str(key))
            if key in subspaces:
                action_to_proto(action[key], subspaces[key], d.values.add(), f"{path}.{key}")
            else:
                value_to_proto(action[key], d.values.add(), f"{path}.{key}")
    else:
        raise InternalError(f"{path}: the env's action space has no kind")


def check_seed(seed: Any, path: str = "seed") -> int:
    """A seed as the wire's uint64; InvalidArgumentError otherwise."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise InvalidArgumentError(f"{path} must be an int, got a {type(seed).__name__}")
    value = int(seed)
    if not 0 <= value <= _UINT64_MAX:
        raise InvalidArgumentError(f"{path} = {value} must be in [0, 2**64 - 1]")
    return value
