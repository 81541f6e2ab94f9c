"""Keep numba's on-disk cache in step with the package's sources.

numba keys a cached function on its own file only, so a jitted caller that inlines a
callee from another file keeps the old callee's code after that file changes.  Here the
whole package cache is dropped whenever any source it can depend on changes: a sha256 over
every module of the package that imports numba, plus the package modules those import
(their constants are compiled in), is compared with a stamp kept in each cache folder.
``check()`` runs when ``contractile_gym`` is imported, before any jitted module is.

The cache folder is the one numba picks: ``$NUMBA_CACHE_DIR/<dir>_<sha1>`` when set, else
the module's ``__pycache__`` when writable, else numba's user-wide cache folder (e.g.
``~/.cache/numba/<dir>_<sha1>``, for a read-only install).  A cache folder set only in
``.numba_config.yaml`` is followed when numba is imported before ``contractile_gym``.
Failures to read or write the cache only log at debug level: numba then compiles or
caches as it would anyway.
"""

from __future__ import annotations

import hashlib
import logging
import os
import re
import sys
import tempfile
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
PACKAGE = PACKAGE_DIR.name
STAMP_NAME = "contractile_gym-numba-sources.sha256"
CACHE_SUFFIXES = (".nbi", ".nbc")

log = logging.getLogger(__name__)


# import statements, found by a regular expression rather than ast (10x faster; a match
# inside a docstring only makes the key cover one more file)
_IMPORT = re.compile(rb"^[ \t]*(?:from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#;]*)"
                     rb"|import[ \t]+([^\n#;]*))", re.MULTILINE)


def _imports(source: bytes, module: str, is_package: bool) -> set[str]:
    """Every module name ``source`` imports (``from a import b`` gives ``a`` and ``a.b``)."""
    out: set[str] = set()
    for base, names, plain in _IMPORT.findall(source):
        if plain:
            out.update(n.split()[0].decode() for n in plain.split(b",") if n.strip())
            continue
        base = base.decode()
        level = len(base) - len(base.lstrip("."))
        if level:  # relative: resolve against this module's package
            parts = module.split(".")
            keep = len(parts) - level + (1 if is_package else 0)
            base = ".".join(parts[:keep] + ([base[level:]] if base[level:] else []))
        out.add(base)
        names = re.sub(rb"#[^\n]*", b"", names).strip(b"()")  # comments in a (...) list
        out.update(f"{base}.{n.split()[0].decode()}" for n in names.split(b",") if n.strip())
    return out


def numba_sources(package_dir: Path = PACKAGE_DIR) -> tuple[list[Path], list[Path]]:
    """``(jitted, sources)``: the package's modules that import numba, and those with every
    package module they import (transitively) -- what compiled code can depend on."""
    modules: dict[str, Path] = {}
    imports: dict[str, set[str]] = {}
    for path in package_dir.rglob("*.py"):
        if path.name == "_numba_cache.py":
            continue  # imports numba only to find its cache folder
        parts = [PACKAGE, *path.relative_to(package_dir).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        name = ".".join(parts)
        modules[name] = path
        imports[name] = _imports(path.read_bytes(), name, path.name == "__init__.py")
    jitted = [name for name, names in imports.items()
              if any(n == "numba" or n.startswith("numba.") for n in names)]
    seen: set[str] = set()
    todo = list(jitted)
    while todo:
        name = todo.pop()
        if name in seen or name not in imports:
            continue
        seen.add(name)
        todo.extend(imports[name])
    return sorted(modules[n] for n in jitted), sorted(modules[n] for n in seen)


def sources_key(paths: list[Path], package_dir: Path = PACKAGE_DIR) -> str:
    """sha256 over the relative names and contents of ``paths``."""
    h = hashlib.sha256()
    for path in paths:
        h.update(path.relative_to(package_dir).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def _numba_subpath(source_dir: Path) -> str:
    # numba.core.caching._CacheLocator.get_suitable_cache_subpath
    subpath = os.path.abspath(source_dir)
    return "_".join([os.path.basename(subpath), hashlib.sha1(subpath.encode()).hexdigest()])


def _writable(folder: Path) -> bool:
    # the test numba's locators make before choosing a folder
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def cache_dir(source_dir: Path) -> Path | None:
    """The folder numba caches ``source_dir``'s functions in (None: none is writable)."""
    if "numba" in sys.modules:  # numba's own setting (env or .numba_config.yaml)
        override = sys.modules["numba"].config.CACHE_DIR
    else:
        override = os.environ.get("NUMBA_CACHE_DIR", "")
    if override:
        folder = Path(override) / _numba_subpath(source_dir)
        return folder if _writable(folder) else None
    folder = source_dir / "__pycache__"
    if _writable(folder):
        return folder
    from numba.misc.appdirs import AppDirs  # only for read-only installs

    folder = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir,
                  _numba_subpath(source_dir))
    return folder if _writable(folder) else None


def refresh(folder: Path, key: str) -> int:
    """Delete the numba cache files in ``folder`` unless its stamp equals ``key``; then
    stamp it.  Returns the number of files deleted."""
    stamp = folder / STAMP_NAME
    try:
        if stamp.read_text().strip() == key:
            return 0
    except (OSError, ValueError):  # missing or unreadable: treat as stale
        pass
    removed = 0
    for path in folder.iterdir():
        if path.suffix in CACHE_SUFFIXES:
            try:
                path.unlink()
                removed += 1
            except FileNotFoundError:  # another process got there first
                pass
    # stamp last and atomically, so a concurrent import never sees the new key with old files
    tmp = folder / f"{STAMP_NAME}.{os.getpid()}.tmp"
    tmp.write_text(key + "\n")
    os.replace(tmp, stamp)
    return removed


def check(package_dir: Path = PACKAGE_DIR) -> int:
    """Drop the package's numba cache if its sources changed since it was written.

    Returns the number of cache files deleted; file-system trouble is logged, not raised.
    """
    try:
        jitted, sources = numba_sources(package_dir)
        key = sources_key(sources, package_dir)
        removed = 0
        for source_dir in sorted({p.parent for p in jitted}):
            folder = cache_dir(source_dir)
            if folder is not None:
                removed += refresh(folder, key)
    except (OSError, ValueError, ImportError) as err:  # never break the package's import
        log.debug("numba cache check skipped: %s", err)
        return 0
    if removed:
        log.warning("contractile_gym: the numba core's sources changed since it was cached; "
                    "it will be recompiled (%d stale cache files removed)", removed)
    return removed
