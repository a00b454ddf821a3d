"""Datagrams the kernel dropped on a process's UDP sockets (a full receive buffer).

An LCM subscriber cannot see these itself: liblcm reads what the socket holds and never learns of
what did not fit. The kernel counts them per socket, in the ``drops`` column of
``/proc/PID/net/udp`` (the table of the process's network namespace); the process's sockets are
the ``socket:[inode]`` links in ``/proc/PID/fd``. With udpm every socket joined to the group gets
every channel's datagrams, so a drop on ttbot-rt's own listening sockets (TT_CONTROL, the model
channels) may have been any channel's, a command or a model among them.
"""

from __future__ import annotations

import os
from typing import Dict, Optional


def socket_inodes(pid: int) -> set:
    out = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                out.add(int(link[8:-1]))
    except OSError:
        pass
    return out


def drops(pid: int) -> Optional[Dict[int, int]]:
    """inode -> kernel drop count of every UDP socket of `pid`; None once it has gone."""
    inodes = socket_inodes(pid)
    if not inodes and not os.path.exists(f"/proc/{pid}"):
        return None
    out: Dict[int, int] = {}
    for table in ("udp", "udp6"):
        try:
            with open(f"/proc/{pid}/net/{table}") as f:
                next(f)  # the header
                for line in f:
                    cols = line.split()
                    inode = int(cols[9])
                    if inode in inodes:
                        out[inode] = int(cols[-1])
        except (OSError, StopIteration):
            continue
    return out
