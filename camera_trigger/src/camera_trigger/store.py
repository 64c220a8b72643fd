"""Never-overwrite storage of inspection files (docs/CONTRACTS.md 8.4), ROS-free.

- `run_id()`: the UTC wall clock at start, `YYYYMMDDTHHMMSSZ`; `unique_run_id(folder, prefix)` adds
  `-p<pid>` when a file of that second already exists there (two starts in one second).
- `write_new(path, data)`: writes to a temporary name in the same folder, fsyncs it, and links it to
  `path` with `os.link`, which fails with FileExistsError if `path` exists (the no-replace check is
  done by the kernel, atomically; a plain `os.rename` would replace silently). The temporary file is
  removed in every case; the folder is fsynced so the new name survives a power cut.
- `StoreLedger`: counts what was stored and lists every file that could not be (full disk,
  unwritable folder, name taken) with the errno name, so a report can list the shots whose image
  is missing instead of dropping them.
"""
import errno
import os
import time
from typing import Any, Callable, Dict, List, Optional


def run_id(now_s: Optional[float] = None) -> str:
    return time.strftime("%Y%m%dT%H%M%SZ", time.gmtime(time.time() if now_s is None else now_s))


def unique_run_id(folder: str, prefix: str = "", now_s: Optional[float] = None) -> str:
    """run_id(), plus -p<pid> if `folder` already holds a name starting with prefix + run id."""
    rid = run_id(now_s)
    try:
        taken = any(n.startswith(prefix + rid) for n in os.listdir(folder))
    except FileNotFoundError:
        taken = False
    return "%s-p%d" % (rid, os.getpid()) if taken else rid


def _fsync_dir(folder: str) -> None:
    fd = os.open(folder or ".", os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_new(path: str, data: bytes = b"", fill: Optional[Callable[[str], None]] = None) -> None:
    """Creates `path` with `data` (or with whatever `fill(tmp_path)` writes into the temporary
    file, e.g. a metadata library that edits a file in place), never replacing an existing file.
    Raises FileExistsError if `path` exists, OSError (ENOSPC, EACCES, EFBIG ...) if it cannot be
    written; nothing is left behind on failure."""
    folder = os.path.dirname(path)
    if os.path.lexists(path):
        raise FileExistsError(errno.EEXIST, "refusing to overwrite", path)
    tmp = os.path.join(folder, ".%s.%d.tmp" % (os.path.basename(path), os.getpid()))
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    try:
        try:
            view = memoryview(data)
            while view:
                n = os.write(fd, view)
                view = view[n:]
        finally:
            os.close(fd)
        if fill is not None:
            fill(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.link(tmp, path)  # EEXIST if the name appeared meanwhile: never a replace
    finally:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
    _fsync_dir(folder)


def error_name(ex: BaseException) -> str:
    """'ENOSPC: No space left on device' for an OSError, the text otherwise."""
    if isinstance(ex, OSError) and ex.errno:
        return "%s: %s" % (errno.errorcode.get(ex.errno, str(ex.errno)), ex.strerror)
    return str(ex)


class StoreLedger:
    """What was stored and what was not. `not_stored` entries: {'file', 'what', 'error', ...}."""

    def __init__(self):
        self.stored = 0
        self.not_stored: List[Dict[str, Any]] = []

    def write(self, path: str, data: bytes = b"", what: str = "", fill=None, **info) -> bool:
        try:
            write_new(path, data, fill)
        except (OSError, ValueError, RuntimeError) as ex:
            # RuntimeError/ValueError: a metadata library failing on a truncated temporary file
            entry = {"file": os.path.basename(path), "what": what, "error": error_name(ex)}
            entry.update(info)
            self.not_stored.append(entry)
            return False
        self.stored += 1
        return True

    def summary(self) -> Dict[str, Any]:
        return {"files_stored": self.stored, "files_not_stored": len(self.not_stored),
                "not_stored": list(self.not_stored)}
