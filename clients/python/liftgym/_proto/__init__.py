"""The generated liftgym.v1 protocol module.

The build generates ``liftgym_pb2.py`` into this folder (``build/python/liftgym/_proto/``) with
``protoc -I proto/liftgym/v1``, so the module is named ``liftgym_pb2`` rather than
``liftgym.v1.liftgym_pb2``. It is imported from here first, then as a top-level module for
setups that put the generated folder itself on ``sys.path``.
"""

try:
    from . import liftgym_pb2  # noqa: F401
except ImportError:  # pragma: no cover - depends on how the package is laid out
    try:
        import liftgym_pb2  # type: ignore[no-redef]  # noqa: F401
    except ImportError as error:
        raise ImportError(
            "liftgym: the generated protocol module liftgym_pb2 was not found. Build it with "
            "`cmake --build build --target liftgym_python` and put build/python on PYTHONPATH "
            "(it is generated from proto/liftgym/v1/liftgym.proto)."
        ) from error

pb = liftgym_pb2

__all__ = ["pb", "liftgym_pb2"]
