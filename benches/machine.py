"""The machine a benchmark ran on, for the results tables of benches/results/."""

import platform


def cpu_name() -> str:
    """The CPU's model name (Linux's /proc/cpuinfo), or what the platform module says."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"
