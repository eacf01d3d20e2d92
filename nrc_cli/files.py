"""How nrc reads a file a user gave it and writes a file a user will keep: the one home for both.

Reading (:func:`read_bytes`, :func:`read_text`): only a regular file, at most a stated size (a
FIFO would block, ``/dev/zero`` never end), its problem said in one sentence.

Writing (:func:`write_inside`, :func:`folder_inside`): a file lands inside the folder the user
named, whatever symlinks were planted there, and whole or not at all: it is written to a new
temporary file beside its place (created exclusively, never following a link) and renamed over
it. What is already at that place must be a regular file: a symlink, a FIFO or a device node is
refused, not replaced (as root, ``-o /dev/null`` would otherwise replace the system's
``/dev/null``).
"""

from __future__ import annotations

import os
import stat
import uuid
from pathlib import Path

from nrc_cli.errors import NrcError


class FileProblem(NrcError):
    """A file nrc cannot read or write as asked: ``path``, and ``problem``, the sentence a user
    sees after its name."""

    exit_code = 2

    def __init__(self, path: str | os.PathLike, problem: str) -> None:
        self.path, self.problem = path, problem
        super().__init__(f"{path}: {problem}")


def read_bytes(path: str | os.PathLike, limit: int, what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; FileProblem saying why not."""
    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise FileProblem(path, "no such file") from None
    except OSError as exc:
        raise FileProblem(path, f"cannot be read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(info.st_mode):
        raise FileProblem(path, f"is a directory, expected a {what}")
    if not stat.S_ISREG(info.st_mode):
        raise FileProblem(path, f"is not a regular file (a device, pipe or socket); give a {what}")
    too_big = f"is larger than {_size(limit)}, which no {what} needs; is it the right file?"
    if info.st_size > limit:
        raise FileProblem(path, too_big)
    try:
        # O_NONBLOCK: should it have become a FIFO since the check, opening it does not block
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise FileProblem(path, f"is not a regular file (a device, pipe or socket); give a {what}")
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise FileProblem(path, f"cannot be read: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise FileProblem(path, too_big)
    return raw


def read_text(path: str | os.PathLike, limit: int, what: str = "file") -> str:
    """A regular file's UTF-8 text (at most ``limit`` bytes); FileProblem saying why not."""
    raw = read_bytes(path, limit, what)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileProblem(path, f"cannot be read: it is not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def _size(n: int) -> str:
    return f"{n / 2**20:g} MB" if n >= 2**20 else f"{n / 2**10:g} KB" if n >= 2**10 else f"{n} bytes"


def folder_inside(root: str | os.PathLike, *parts: str) -> Path:
    """``root/parts...`` created if need be, checked to be inside ``root`` once every symlink is
    resolved (a link planted at ``root/part`` to elsewhere is refused); ``root`` itself is the
    user's choice and may be a link. FileProblem if not."""
    if not str(root).strip():
        raise FileProblem(repr(str(root)), "is empty: name a folder")
    base = Path(root)
    base.mkdir(parents=True, exist_ok=True)
    real = base.resolve()
    folder = base.joinpath(*parts)
    if any(p in ("", ".", "..") or "/" in p or os.sep in p for p in parts):
        raise FileProblem(base, f"{'/'.join(parts)!r} is not a plain name inside it")
    folder.mkdir(parents=True, exist_ok=True)
    if not folder.resolve().is_relative_to(real):
        raise FileProblem(folder, f"leads outside {base} (a symbolic link to {folder.resolve()}); remove it")
    return folder


def check_target(path: str | os.PathLike) -> Path:
    """A path nrc may write a file to: new, or a regular file (not a link, a FIFO, a device or a
    folder). FileProblem if not."""
    path = Path(path)
    if not path.name or path.name in (".", ".."):
        raise FileProblem(path, "is not a file name")
    try:
        info = path.lstat()
    except FileNotFoundError:
        return path
    if stat.S_ISLNK(info.st_mode):
        raise FileProblem(path, "is a symbolic link; nrc writes only a regular file or a new path")
    if stat.S_ISDIR(info.st_mode):
        raise FileProblem(path, "is a directory; give a file name")
    if not stat.S_ISREG(info.st_mode):
        raise FileProblem(
            path, "is not a regular file (a device, pipe or socket); nrc writes a regular file or a new path"
        )
    return path


def write_file(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` whole: to a new temporary file beside it (created exclusively,
    not following links), then renamed over it. ``path`` must be new or a regular file
    (:func:`check_target`); OSError from the disk passes through."""
    path = check_target(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o644)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        check_target(path)  # still not a link or a device: nothing was planted meanwhile
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_inside(folder: str | os.PathLike, name: str, data: bytes | str) -> Path:
    """Write ``folder/name`` whole (:func:`write_file`), ``name`` a plain file name and the file
    inside ``folder`` however its links resolve. FileProblem if it would land elsewhere."""
    folder = Path(folder)
    if not name or name in (".", "..") or "/" in name or os.sep in name:
        raise FileProblem(folder, f"{name!r} is not a plain file name")
    target = folder / name
    if target.resolve().parent != folder.resolve():
        raise FileProblem(target, f"leads outside {folder} (to {target.resolve()}); remove the link")
    return write_file(target, data)
