"""Generated code compiled once per machine: casadi functions as cached shared libraries.

casadi evaluates an SX function in its virtual machine; generating its C
code and compiling it removes the interpretation (``mpc-v2``'s derivative
function: 0.07 -> 0.05 ms per call, most of the rest is Python's call
overhead; the single-track model's, with its RK4 sub-steps, gains more --
``python -m benchmarks.mpc_solve``).  The library is named by a hash of the
generated source (:mod:`followers.native_build`), so a changed problem --
another weight, horizon or model -- builds a new one and an unchanged one
is loaded from the cache in milliseconds.

Without a C compiler, or when a build fails, the uncompiled function is used
and one line says so (once per process).
"""

from __future__ import annotations

import logging
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from followers.native_build import BuildFailed, CompilerNotFound, compiler, shared_library

LOG = logging.getLogger(__name__)
#: Compiler flags of the generated code.
FLAGS = ("-O2",)
_noticed: set[str] = set()


@dataclass(frozen=True)
class JitReport:
    """How a function is evaluated.

    Attributes
    ----------
    compiled
        True when the compiled library is used.
    built
        True when this call compiled it (False: taken from the cache, or not compiled).
    library
        The shared library, or None.
    reason
        Why the function is not compiled ("" when it is).
    """

    compiled: bool
    built: bool
    library: Path | None
    reason: str = ""


def _notice(reason: str) -> None:
    if reason not in _noticed:
        _noticed.add(reason)
        LOG.warning("MPC code generation off, using casadi's uncompiled functions: %s", reason)


def compile_function(function: Any, enabled: bool = True) -> tuple[Any, JitReport]:
    """``function`` compiled to machine code (from the cache when built before), or itself.

    Parameters
    ----------
    function
        A casadi ``Function`` (SX) that code generation supports.
    enabled
        False: return ``function`` unchanged.

    Returns
    -------
    tuple
        The function to call (a casadi ``external`` or ``function``) and a :class:`JitReport`.
    """
    import casadi as ca

    if not enabled:
        return function, JitReport(False, False, None, "disabled")
    with tempfile.TemporaryDirectory(prefix="ftl-mpc-") as tmp:
        generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
        generator.add(function)
        source = Path(generator.generate(tmp + "/"))
        try:
            library = shared_library(function.name(), source, FLAGS, subdir="mpc")
        except (CompilerNotFound, BuildFailed) as err:
            _notice(str(err).splitlines()[0])
            return function, JitReport(False, False, None, str(err))
    loaded = ca.external(function.name(), str(library.path))
    return loaded, JitReport(True, library.built, library.path)


def casadi_jit_options() -> dict[str, Any]:
    """Options that make a casadi ``nlpsol`` compile its own functions at construction (no cache).

    Raises
    ------
    CompilerNotFound
        If there is no C compiler.
    """
    return {"jit": True, "compiler": "shell",
            "jit_options": {"compiler": compiler(), "flags": list(FLAGS), "verbose": False}}
