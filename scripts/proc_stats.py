"""What /proc says of a live process (CPU seconds, RSS, peak RSS, write
calls), and a free loopback port: the measuring helpers scripts/soak.py and
scripts/camera-cost.py share. Every reader returns None for a process that
is gone or a field it cannot read."""

import os
import random
import socket

CLK_TCK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")


def free_port():
    """A TCP port on 127.0.0.1 nothing listens on right now."""
    for _ in range(200):
        p = random.randint(20000, 32000)
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", p))
                return p
            except OSError:
                continue
    raise SystemExit("no free port")


def cpu_seconds(pid):
    """User + system CPU seconds so far (/proc/PID/stat), or None."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / CLK_TCK
    except (OSError, IndexError, ValueError):
        return None


def rss_bytes(pid):
    """Resident set size in bytes (/proc/PID/statm), or None."""
    try:
        with open(f"/proc/{pid}/statm") as f:
            return int(f.read().split()[1]) * PAGE
    except (OSError, IndexError, ValueError):
        return None


def proc_stats(pid):
    """(rss bytes, cpu seconds) of a live process, or None."""
    rss, cpu = rss_bytes(pid), cpu_seconds(pid)
    if rss is None or cpu is None:
        return None
    return rss, cpu


def vm_hwm_mb(pid):
    """Peak RSS (VmHWM) in MB, or None."""
    return _status_field(pid, "/proc/{pid}/status", "VmHWM:", lambda v: round(int(v) / 1024, 1))


def write_syscalls(pid):
    """write(2)-family calls so far (/proc/PID/io syscw), or None."""
    return _status_field(pid, "/proc/{pid}/io", "syscw:", int)


def _status_field(pid, path, name, parse):
    try:
        with open(path.format(pid=pid)) as f:
            for line in f:
                if line.startswith(name):
                    return parse(line.split()[1])
    except (OSError, IndexError, ValueError):
        return None
    return None
