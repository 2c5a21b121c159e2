"""C sources compiled once per machine into a cache of shared libraries.

Two users: the MPC's generated derivative code (:mod:`followers.casadi_jit`)
and the onboard firmware's protocol core (the simulated car runs it).
A library is named by a hash of its source text, compiler and flags, so a
changed source builds a new library and an unchanged one is reused; a build
goes to a temporary name first and is renamed into place, so processes that
build the same library at once never load a half-written file.

The compiler is ``$CC`` (else ``cc``); the cache is ``$FTL_CACHE_DIR``
(else ``~/.cache/follow-the-leader``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from vehicle_model.errors import ConfigError


class CompilerNotFound(ConfigError):
    """No C compiler: ``$CC`` (or ``cc``) is not on ``PATH``."""


class BuildFailed(ConfigError):
    """The C compiler rejected a source."""


def cache_dir() -> Path:
    """Where compiled libraries are kept (``$FTL_CACHE_DIR``, else ``~/.cache/follow-the-leader``)."""
    return Path(os.environ.get("FTL_CACHE_DIR", Path.home() / ".cache" / "follow-the-leader"))


def compiler() -> str:
    """Path of the C compiler (``$CC``, else ``cc``).

    Raises
    ------
    CompilerNotFound
        If it is not on ``PATH``.
    """
    name = os.environ.get("CC", "cc")
    found = shutil.which(name)
    if found is None:
        raise CompilerNotFound(f"no C compiler: {name!r} is not on PATH (set CC)")
    return found


@dataclass(frozen=True)
class Library:
    """A compiled shared library: its path and whether this call built it."""

    path: Path
    built: bool


def shared_library(name: str, source: str | Path, flags: tuple[str, ...] = ("-O2",),
                   subdir: str = "", depends: tuple[Path, ...] = ()) -> Library:
    """The shared library of one C source, compiled on first use and then taken from the cache.

    Parameters
    ----------
    name
        Stem of the library file (``lib`` prefix and hash are added).
    source
        Path of the C file; it is hashed by content.
    flags
        Compiler flags besides ``-shared -fPIC``.
    subdir
        Folder under :func:`cache_dir`.
    depends
        Further files the build reads (headers); hashed with the source.

    Raises
    ------
    CompilerNotFound
        If no C compiler is found (only when the library is not cached yet).
    BuildFailed
        If compilation fails; the message holds the compiler's output.
    """
    source = Path(source)
    cc_name = os.environ.get("CC", "cc")
    text = b"".join(Path(f).read_bytes() for f in (source, *depends))
    key = hashlib.sha256(text + repr((cc_name, flags)).encode()).hexdigest()[:16]
    target = cache_dir() / subdir / f"lib{name}-{key}.so"
    if target.exists():
        return Library(target, False)
    cc = compiler()
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_name(f"{target.name}.{os.getpid()}.partial")
    result = subprocess.run([cc, *flags, "-shared", "-fPIC", "-o", str(partial), str(source)],
                            capture_output=True, text=True)
    if result.returncode != 0:
        partial.unlink(missing_ok=True)
        raise BuildFailed(f"compiling {source.name} failed: {result.stderr.strip()}")
    os.replace(partial, target)
    return Library(target, True)
