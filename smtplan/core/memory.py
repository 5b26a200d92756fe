"""How the process's C heap keeps the memory Z3 frees (glibc only).

A Z3 context touches about 16 MB when it is made, in blocks of several MiB.  glibc maps a
block above its *mmap threshold* afresh and unmaps it when it is freed, and returns free memory
at the top of its heap to the system beyond its *trim threshold*.  The thresholds start at
128 KiB and grow only as such blocks are freed (the mmap threshold to the block's size, at most
32 MiB; the trim threshold to twice that).  Until they have grown, every context is made in
fresh pages: 11 ms against 1 ms, so that a process's first plans of trial 2 took 14-19 ms
against 6 ms (the median of its second to sixth solve).  :func:`keep_freed_memory` sets both
thresholds at once where they grow to at most (32 and 64 MiB); no answer depends on it.
Lower fixed values are worse than none: with an mmap threshold of 8 MiB, below Z3's largest
block, every context was mapped afresh for good (17 ms a plan).  The price is the freed memory
the heap keeps: a 24-hour closed loop peaked at 103 MB instead of 70 MB.

An environment that fixes the thresholds (glibc's ``MALLOC_*_`` variables or its
``glibc.malloc`` tunables) is someone's choice, and is kept, unless the caller knows that it is
not the user's (Dask starts its workers with ``MALLOC_TRIM_THRESHOLD_``, which also stops the
thresholds' growth: there a run of a study took 0.45-0.55 s of CPU against 0.3 s).
"""

from __future__ import annotations

import os
from collections.abc import Mapping

__all__ = [
    "FIXING_TUNABLES",
    "FIXING_VARIABLES",
    "MMAP_THRESHOLD",
    "TRIM_THRESHOLD",
    "fixed_malloc_thresholds",
    "keep_freed_memory",
]

#: the environment variables and tunables with which glibc fixes its malloc thresholds (any of
#: them turns off the mmap threshold's growth)
FIXING_VARIABLES = (
    "MALLOC_TRIM_THRESHOLD_",
    "MALLOC_MMAP_THRESHOLD_",
    "MALLOC_TOP_PAD_",
    "MALLOC_MMAP_MAX_",
)
FIXING_TUNABLES = (
    "glibc.malloc.trim_threshold",
    "glibc.malloc.mmap_threshold",
    "glibc.malloc.top_pad",
    "glibc.malloc.mmap_max",
)
#: where glibc's thresholds grow to at most on a 64-bit system: the mmap threshold 32 MiB,
#: the trim threshold twice the mmap threshold
MMAP_THRESHOLD = 32 * 1024 * 1024
TRIM_THRESHOLD = 2 * MMAP_THRESHOLD
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # mallopt's parameters (malloc.h)
_kept = False


def fixed_malloc_thresholds(environ: Mapping[str, str]) -> bool:
    """Whether a process started with ``environ`` has glibc's malloc thresholds fixed."""
    tunables = environ.get("GLIBC_TUNABLES", "")
    return any(v in environ for v in FIXING_VARIABLES) or any(
        t + "=" in tunables for t in FIXING_TUNABLES
    )


def _glibc() -> bool:
    """Whether the C library is glibc (asked of the library itself: ``platform`` costs 3 ms to
    import, on a process's first plan)."""
    try:
        return (os.confstr("CS_GNU_LIBC_VERSION") or "").startswith("glibc")
    except (AttributeError, ValueError, OSError):  # no confstr, or not a name it knows
        return False


def keep_freed_memory(*, override: bool = False) -> bool:
    """Set glibc's thresholds where they grow to (see the module docstring), once per process;
    an environment that fixed them is kept unless ``override``.  Return whether they were set
    (never on a C library other than glibc)."""
    global _kept
    if _kept or (fixed_malloc_thresholds(os.environ) and not override):
        return False
    import ctypes

    _kept = True
    if not _glibc():
        return False
    mallopt = ctypes.CDLL(None).mallopt
    return bool(
        mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD) and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD)
    )
