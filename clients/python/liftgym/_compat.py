"""Optional Gymnasium integration.

When ``gymnasium`` is importable, envs subclass ``gymnasium.Env`` (vector envs
``gymnasium.vector.VectorEnv``) and spaces are ``gymnasium.spaces`` objects. Setting the
environment variable ``LIFTGYM_NO_GYMNASIUM=1`` forces liftgym's own classes even then, which
is how the fallback is tested on machines that have Gymnasium.
"""

from __future__ import annotations

import os
from typing import Any, Optional

gymnasium: Optional[Any]
if os.environ.get("LIFTGYM_NO_GYMNASIUM", "") not in ("", "0"):
    gymnasium = None
else:
    try:
        import gymnasium  # type: ignore[no-redef]
        import gymnasium.spaces  # noqa: F401
        import gymnasium.vector  # noqa: F401
    except ImportError:
        gymnasium = None

GYMNASIUM_AVAILABLE = gymnasium is not None

__all__ = ["gymnasium", "GYMNASIUM_AVAILABLE"]
