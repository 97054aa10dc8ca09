"""Writing results safely: atomic replacement under unique temporary names, and one writer
per run directory.

A reader sees the old file or the new one, never half of one, and two processes never share
a temporary name. A run directory is held by an OS lock on the directory itself (flock, no
lock file), released when the holding process ends, however it ends; a directory a failed
command created and left empty is removed again (``abandon_claims``).
"""

import fcntl
import json
import os
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from odobench.errors import OdobenchError

# run directories held: (locked fd, the folders this process created for it, innermost first)
_held: dict[Path, tuple[int, list[Path]]] = {}


def temporary_sibling(path: Path) -> Path:
    """A unique hidden name next to ``path``, keeping its suffix."""
    path = Path(path)
    return path.with_name(f".{path.stem}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp{path.suffix}")


@contextmanager
def atomic_target(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path``, on error it goes."""
    path = Path(path)
    tmp = temporary_sibling(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path: str | Path, text: str) -> Path:
    with atomic_target(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_json_atomic(path: str | Path, payload) -> Path:
    """``payload`` as indented JSON at ``path``, atomically. NaN or infinity anywhere in it is
    an error naming the file (it would not be valid JSON); so is an object JSON cannot hold
    (TypeError), before anything is written."""
    path = Path(path)
    try:
        text = json.dumps(payload, indent=2, allow_nan=False)
    except ValueError as e:
        raise OdobenchError(f"{path}: refusing to write a non-finite number ({e})") from None
    return write_text_atomic(path, text)


def read_json_record(path: str | Path) -> dict | None:
    """A kept JSON object (a cache's record), or None where there is none or it is unreadable
    (the caller computes it again)."""
    try:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        return None
    return record if isinstance(record, dict) else None


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """matplotlib ``fig`` as an image at ``path`` (format from its suffix), atomically."""
    path = Path(path)
    with atomic_target(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path


def lock_directory(path: Path, what: str = "--out") -> int:
    """An exclusive, non-blocking OS lock on the directory ``path``: its file descriptor
    (close it to release). Another holder, in this process or another, is refused."""
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise OdobenchError(
            f"{what}: '{path}' is in use by another odobench run; wait for it or choose "
            f"another directory"
        ) from None
    return fd


def claim_directory(path: str | Path, what: str = "--out") -> Path:
    """Create the run directory ``path`` if needed, check that it is writable, and hold its
    lock for the rest of this process: a second run on it is refused before any work."""
    path = Path(path)
    key = path.resolve()
    if key in _held:
        return path
    if path.exists() and not path.is_dir():
        raise OdobenchError(f"{what}: '{path}' exists and is not a directory")
    created = [p for p in (path.resolve(), *path.resolve().parents) if not p.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = temporary_sibling(path / "probe")
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise OdobenchError(f"{what}: cannot write into '{path}' ({e.strerror})") from None
    try:
        _held[key] = (lock_directory(path, what), created)
    except OdobenchError:
        _remove_if_empty(created)
        raise
    return path


def _remove_if_empty(folders: list[Path]) -> None:
    """Remove the folders a claim created (innermost first) while they are empty."""
    for folder in folders:
        if not folder.is_dir() or any(folder.iterdir()):
            return
        folder.rmdir()


def check_writable_file(path: str | Path, what: str) -> Path:
    """A file to be written later: its folder exists and is writable, it is no directory."""
    path = Path(path)
    if path.is_dir():
        raise OdobenchError(f"{what}: '{path}' is a directory")
    folder = path.parent
    if not folder.is_dir():
        raise OdobenchError(f"{what}: the folder '{folder}' does not exist")
    if not os.access(folder, os.W_OK):
        raise OdobenchError(f"{what}: cannot write into '{folder}'")
    return path


def release_directory(path: str | Path) -> None:
    """Give up this process's lock on a run directory (a process's end does it too)."""
    held = _held.pop(Path(path).resolve(), None)
    if held is not None:
        os.close(held[0])


def abandon_claims() -> None:
    """After a failed command: release every run directory, removing those it created and
    left empty, so that a refused input leaves nothing behind."""
    for key, (fd, created) in list(_held.items()):
        os.close(fd)
        del _held[key]
        _remove_if_empty(created)
