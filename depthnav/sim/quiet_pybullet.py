"""PyBullet, imported with its banner silenced.

The C library prints ``pybullet build time: ...`` at import (on stdout or stderr, depending on what
was imported before it); it would be the first line of every command's output and corrupt anything
piped to another program. Both file descriptors point at /dev/null around the import, and Python's
and C's buffers are flushed before they are restored. An import error is still raised as usual.
"""

from __future__ import annotations

import ctypes
import io
import os
import sys


def _import_quietly():
    try:
        fds = [sys.stdout.fileno(), sys.stderr.fileno()]
    except (AttributeError, ValueError, io.UnsupportedOperation):  # no real streams (captured): nothing to hide
        import pybullet

        return pybullet
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    saved = [os.dup(fd) for fd in fds]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        import pybullet

        for stream in (sys.stdout, sys.stderr):
            stream.flush()
        ctypes.CDLL(None).fflush(None)
    finally:
        for fd, old in zip(fds, saved):
            os.dup2(old, fd)
            os.close(old)
        os.close(devnull)
    return pybullet


p = _import_quietly()
