"""Whether the compiled numerical kernels are on disk yet.

The kernels (``spacenav.core`` and a few others) are compiled by numba on their first call and
cached next to their sources (or under ``NUMBA_CACHE_DIR``). The first run after an install
compiles them for about a minute; the command line says so instead of sitting silent
(:func:`uncompiled_modules`). ``make demo`` and ``make test`` compile them once at set-up.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from types import ModuleType


def uncompiled_modules(modules: Iterable[ModuleType] | None = None) -> list[str]:
    """Names of the ``modules`` (default: every loaded ``spacenav`` module) with cached numba
    kernels none of which is on disk yet: their kernels compile on first call. (Kernels a
    command never calls stay uncompiled: ask about the modules the command is going to use.)

    A module counts as compiled when one of its kernels has a cache index (helpers that are only
    inlined into other kernels never get one). Uses numba's cache objects (``Dispatcher._cache``);
    when numba's internals differ, reports nothing rather than fail.
    """
    from numba.core.registry import CPUDispatcher

    if modules is None:
        modules = [m for name, m in list(sys.modules.items()) if name.startswith("spacenav.") and m is not None]
    missing = []
    for module in modules:
        indexes = []
        for obj in list(vars(module).values()):
            if isinstance(obj, CPUDispatcher) and getattr(obj, "__module__", None) == module.__name__:
                try:
                    indexes.append(obj._cache._cache_file._index_path)
                except AttributeError:  # not cached (cache=False), or numba's internals moved
                    continue
        if indexes and not any(os.path.exists(path) for path in indexes):
            missing.append(module.__name__)
    return missing
