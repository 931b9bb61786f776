"""The plugin's C++ kernel library for Python, ``libsinter_kernel.so`` (built by
``scripts/setup.sh`` next to the liggghts binary), loaded once with ctypes: the reduced model
(:mod:`.loop.reduced`) and the force-biased packer (:mod:`.specimen.force_biased`).

Lookup: env ``LIGGGHTS_SINTER_KERNEL``, else ``$LIGGGHTS_BIN/../lib/libsinter_kernel.so``, else the
worktree's ``build/lib``."""
from __future__ import annotations

import ctypes
import os
from pathlib import Path

__all__ = ["KERNEL_NAME", "kernel_library", "STAGE_CALLBACK"]

KERNEL_NAME = "libsinter_kernel.so"
#: the packer's per-stage report: (stage, iterations, s_out, s_in, residual)
STAGE_CALLBACK = ctypes.CFUNCTYPE(None, ctypes.c_long, ctypes.c_long, ctypes.c_double, ctypes.c_double,
                                  ctypes.c_double)
_lib = None


def _declare(lib: ctypes.CDLL) -> None:
    lib.sinter_kernel_n_constants.restype = ctypes.c_int
    lib.sinter_kernel_constant_name.restype = ctypes.c_char_p
    lib.sinter_kernel_constant_name.argtypes = [ctypes.c_int]
    lib.sinter_kernel_run.restype = ctypes.c_int
    lib.sinter_kernel_default_closure_density.restype = ctypes.c_double
    pd = ctypes.POINTER(ctypes.c_double)
    lib.sinter_packing_force_biased.restype = ctypes.c_int
    lib.sinter_packing_force_biased.argtypes = [
        ctypes.c_int, pd, pd, pd, ctypes.c_double, ctypes.c_long, ctypes.c_double, ctypes.c_double,
        ctypes.c_double, STAGE_CALLBACK, pd, ctypes.c_char_p, ctypes.c_int]


def kernel_library() -> ctypes.CDLL:
    """The kernel's shared library (cached); FileNotFoundError naming the paths tried."""
    global _lib
    if _lib is not None:
        return _lib
    tried = []
    if os.environ.get("LIGGGHTS_SINTER_KERNEL"):
        tried.append(Path(os.environ["LIGGGHTS_SINTER_KERNEL"]))
    if os.environ.get("LIGGGHTS_BIN"):
        tried.append(Path(os.environ["LIGGGHTS_BIN"]).resolve().parent.parent / "lib" / KERNEL_NAME)
    tried.append(Path(__file__).resolve().parents[3] / "build" / "lib" / KERNEL_NAME)
    for path in tried:
        if path.is_file():
            lib = ctypes.CDLL(str(path))
            try:
                _declare(lib)
            except AttributeError as e:     # an older build without a newer entry point
                raise FileNotFoundError(f"{path}: {e}; rebuild it with scripts/setup.sh") from None
            _lib = lib
            return lib
    raise FileNotFoundError("no kernel library " + KERNEL_NAME + " (tried: " + ", ".join(map(str, tried))
                            + "); build it with scripts/setup.sh or set LIGGGHTS_SINTER_KERNEL")
