"""Writing files so that a stop at any moment, or a failed write, leaves the previous file whole.

Every checkpoint, round of DAgger data, JSON report and plot goes through `atomic_write`: a temp file in the same
folder, fsync, os.replace. Ctrl-C and SIGTERM are held back while a file is written and raised as soon as it is
done. A write that fails (disk full, quota, a read-only folder, a file-size limit) removes the temp file and
raises WriteFailed naming the file and the error (exit code 1 in the CLI).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import signal
import threading
from pathlib import Path
from typing import Any, BinaryIO, Callable, Iterator

from .errors import WriteFailed

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def atomic_write(path: Path, write: Callable[[BinaryIO], None]) -> None:
    """`write(file)` into a temp file in the same folder, fsync, os.replace, with Ctrl-C and SIGTERM held back."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with stops_deferred():
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(tmp, "wb") as f:
                write(f)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
            dir_fd = os.open(path.parent, os.O_RDONLY)
            try:
                os.fsync(dir_fd)
            finally:
                os.close(dir_fd)
        except (OSError, RuntimeError) as exc:  # torch.save reports a failed write as a RuntimeError
            with contextlib.suppress(OSError):
                tmp.unlink()
            raise WriteFailed(f"{path}: could not write it ({_reason(exc)}); the previous file, if any, is kept") from None


def write_text(path: Path, text: str) -> None:
    """A text file, atomically."""
    atomic_write(path, lambda f: f.write(text.encode("utf-8")))


def write_json(path: Path, data: Any) -> None:
    """A JSON report, atomically."""
    write_text(path, json.dumps(data, indent=2) + "\n")


def save_figure(fig: Any, out: Path) -> None:
    """A matplotlib figure as PNG (or the format out's suffix names), atomically."""
    out = Path(out)
    atomic_write(out, lambda f: fig.savefig(f, format=out.suffix.lstrip(".") or "png"))


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.errno is not None:
        return f"{errno.errorcode.get(exc.errno, exc.errno)}: {exc.strerror}"
    return str(exc).strip().splitlines()[-1][:160] if str(exc).strip() else type(exc).__name__


@contextlib.contextmanager
def stops_deferred() -> Iterator[None]:
    """Record a SIGINT or SIGTERM during the block and deliver it after, to the handler that was in place.

    A Python handler, not a blocked signal mask: with a signal blocked in the main thread the kernel hands it to a
    torch worker thread, and CPython 3.11 then never wakes the main thread to raise it (a Ctrl-C lost under load,
    the run went on to the end and exited 0).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if caught:
        handler = previous[caught[0]]
        if callable(handler):
            handler(caught[0], None)  # SIGINT's default handler raises KeyboardInterrupt; the CLI's SIGTERM one, Terminated
        elif handler == signal.SIG_DFL:
            if caught[0] == signal.SIGINT:
                raise KeyboardInterrupt
            signal.raise_signal(caught[0])
