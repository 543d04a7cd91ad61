"""What a benchmark reports about the process and the machine it ran on."""

from __future__ import annotations

import platform
import resource


def peak_rss_mb() -> float:
    """Peak resident set size of this process (Linux ru_maxrss is in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def machine() -> str:
    """Processor, system and release, as the benchmark reports print them."""
    return f"{platform.processor() or platform.machine()}, {platform.system()} {platform.release()}"
