"""Child processes that end with the process that made them (sweep pool workers, kernel builders)."""

from __future__ import annotations

import sys


def parent_death_signal(signum: int) -> bool:
    """Ask the kernel to send this process ``signum`` when its parent dies (Linux ``prctl(PR_SET_PDEATHSIG)``);
    whether it could (False elsewhere, or where prctl is missing)."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signum), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return False
    return True
