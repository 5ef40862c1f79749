"""numba's on-disk cache for the DEM kernels, keyed by the source of the whole subpackage.

numba's own cache (``cache=True``) checks only the modification time of the file that
defines a compiled function.  The advance kernel of :mod:`.integrator` inlines functions of
:mod:`.forces`, :mod:`.geometry` and :mod:`.neighbours`; after an edit of one of those files
numba would load the stale machine code of the old callees.  This module installs a cache
locator (numba's extension point ``numba.core.caching``, a private API: if a numba version
lacks it, numba's own locators apply) for the functions of
this subpackage whose directory name carries a hash of every source file here, the package
version and the numba version: any change gives a fresh cache directory.

The root directory is ``NUMBA_CACHE_DIR`` if the user set it, else the ``__pycache__``
folder beside these sources, else numba's user-wide cache directory (the same fallbacks
numba uses); numba's own ``NUMBA_CACHE_LOCATOR_CLASSES`` override still wins.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path
from typing import Any

from numba import config
from numba.core import caching

__all__ = ["cache_key", "install"]


def cache_key(directory: Path, version: str) -> str:
    """16 hex digits of the SHA-256 of the ``.py`` sources in ``directory`` and the versions.

    Parameters
    ----------
    directory : Path
        The directory of the kernel sources (its ``*.py`` files are hashed).
    version : str
        The package version (numba's version is added).

    Returns
    -------
    str
    """
    import numba

    h = hashlib.sha256(f"shearband {version} numba {numba.__version__}".encode())
    for path in sorted(directory.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def install(package: str, directory: Path, version: str) -> Path | None:
    """Route the cache of every compiled function of ``package`` to a source-keyed directory.

    Parameters
    ----------
    package : str
        Module prefix of the functions concerned (e.g. ``"shearband.dem.kernels"``).
    directory : Path
        The folder holding the sources of ``package`` (hashed into the key).
    version : str
        The package version (hashed into the key).

    Returns
    -------
    Path or None
        The cache directory, or None if no writable directory was found (then numba's own
        locators apply).
    """
    key = f"{package.replace('.', '-')}-{cache_key(directory, version)}"
    roots = []
    user_dir = getattr(config, "CACHE_DIR", "")  # numba sets its config attributes at import
    if user_dir:
        roots.append(Path(user_dir))
    roots.append(directory / "__pycache__")
    appdirs = getattr(caching, "AppDirs", None)
    if appdirs is not None:
        roots.append(Path(appdirs(appname="numba", appauthor=False).user_cache_dir))
    target = next((root / key for root in roots if _writable(root / key)), None)
    base = getattr(caching, "_CacheLocator", None)
    mixin = getattr(caching, "_SourceFileBackedLocatorMixin", None)
    impl = getattr(caching, "CacheImpl", None)
    if target is None or base is None or mixin is None or impl is None:
        return None  # no writable directory, or a numba without these hooks: its defaults

    class SourceKeyedCacheLocator(mixin, base):  # type: ignore[misc, valid-type]
        """Cache of ``package``'s functions in ``target``; stale when any source changes."""

        def __init__(self, py_func: Any, py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno

        def get_cache_path(self) -> str:
            return str(target)

        def get_source_stamp(self) -> Any:
            return key

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            module = getattr(py_func, "__module__", "") or ""
            if not (module == package or module.startswith(package + ".")):
                return None
            if not os.path.exists(py_file):
                return None
            return cls(py_func, py_file)

    SourceKeyedCacheLocator.__qualname__ = "SourceKeyedCacheLocator"
    locators = impl._locator_classes
    locators[:] = [c for c in locators if getattr(c, "__name__", "") != "SourceKeyedCacheLocator"]
    locators.insert(0, SourceKeyedCacheLocator)
    return target
