"""Writing outputs: a folder as one set (staged beside it, then swapped in), single files atomically,
one lock per output folder, and process hygiene (signals, stale temporaries).

The rules every command follows:

- ``check_out(OUT)`` before any computation: OUT is a folder (or can be made one) whose parent
  can be written.
- ``stage_guard(OUT, fingerprint)`` around a stage: the lock on OUT (a second run with another
  fingerprint is refused with the holder's PID and command, one with the same fingerprint waits),
  stale temporaries of killed runs removed, and SIGTERM/SIGHUP turned into :class:`Terminated`
  so that ``finally`` blocks run (temporaries removed, worker processes stopped).
- ``write_set(OUT, files)``: every file of a run is written into ``.OUT.tmp-PID-XXXX`` beside OUT,
  which is then exchanged with OUT in one ``renameat2(RENAME_EXCHANGE)`` (a reader sees the old
  run or the new one, never a mix; stale files of the old run do not survive). ``keep`` entries
  (the sweep's store) are carried over from the old OUT by hard links. A failure (disk full, a
  blocked path) is one :class:`BipedError` and leaves the previous run as it was.

Temporary names carry the writer's PID; one whose PID is gone is debris of a killed run and is
removed (or, for a half-done fallback swap, put back) by the next run on the same folder.
"""

from __future__ import annotations

import contextlib
import ctypes
import datetime as _dt
import errno
import fcntl
import hashlib
import io
import json
import os
import re
import secrets
import shutil
import signal
import stat
import sys
import threading
import time
from pathlib import Path

import numpy as np

from bipedcli import __version__
from bipedcli.infra.build_info import source_commit as git_commit
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import open_regular, shown

_UMASK = os.umask(0)
os.umask(_UMASK)


def provenance(inputs: dict[str, str] | None = None) -> dict:
    """Package version, git commit, UTC time and the sha256 of each input file."""
    return {"package": "bipedcli", "package_version": __version__, "git_commit": git_commit(),
            "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "inputs": inputs or {}}


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def to_json(obj) -> str:
    return json.dumps(_jsonable(obj), indent=2, allow_nan=False) + "\n"


def table_parquet(df) -> bytes:
    """A table (pandas DataFrame) as parquet bytes, without its index."""
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def text_bytes(data: bytes | str) -> bytes:
    """A file's text as UTF-8; the bytes of a file name that is not UTF-8 (in a message or report) as \\xNN."""
    return data.encode("utf-8", "backslashreplace") if isinstance(data, str) else data


def sha256_bytes(raw: bytes | str) -> str:
    return hashlib.sha256(raw.encode("utf-8", "surrogateescape") if isinstance(raw, str) else raw).hexdigest()


def sha256_file(path: Path) -> str | None:
    """The file's sha256, or None if it cannot be read."""
    h = hashlib.sha256()
    try:
        with open_regular(path) as fh:  # never a FIFO or /dev/zero
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


# --------------------------------------------------------------------------- checks before computing
def out_path(path) -> Path:
    """OUT as an absolute path (``.`` has a name then); a symbolic link to a folder stands for that folder."""
    p = Path(path)
    return Path(os.path.realpath(p)) if p.is_symlink() and p.is_dir() else Path(os.path.abspath(p))


#: the longest file name the file systems we write to take (bytes)
NAME_MAX = 255


def refuse_foreign(out: Path, allowed) -> None:
    """Refuse an OUT holding an entry this command did not write (``allowed``: names, or a test of a name):
    a mistyped --out (a results root, a home folder) loses nothing, and is refused before any computation."""
    ok = allowed if callable(allowed) else set(allowed).__contains__
    if not out.is_dir():
        return
    for p in sorted(out.iterdir()):
        lock_of = p.name[1:-5] if p.name.startswith(".") and p.name.endswith(".lock") else None  # .X.lock
        staged = _STAGED.match(p.name)  # .X.tmp-PID-XXXX / .X.old-PID-XXXX: a set being written into X
        if not ok(p.name) and not is_debris(p.name) and not (lock_of and ok(lock_of)) \
                and not (staged and ok(staged.group(1))):
            holder = live_holder(out)  # the lock first: a running command's files are not foreign
            if holder:
                raise BipedError(f"{out} is in use by {holder}; wait for it to finish or choose another --out")
            raise BipedError(f"{out} holds {p.name}, which is not an output of this command; nothing was "
                             f"written: choose another --out or move it away")


_STAGED = re.compile(r"^\.(.+)\.(?:tmp|old)-\d+-[0-9a-f]+$")


def live_holder(out: Path) -> str | None:
    """``PID N (command)`` of another live process that holds OUT's lock (from its record), else None."""
    try:
        fd = os.open(lock_path(out), os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        info = _holder(fd)
    finally:
        os.close(fd)
    pid = info.get("pid")
    if not isinstance(pid, int) or pid == os.getpid() or not _pid_alive(pid):
        return None
    cmd = str(info.get("command", "unknown command"))
    return f"PID {pid} ({cmd if len(cmd) <= 80 else cmd[:77] + '...'})"


def refuse_links(out: Path, names) -> None:
    """Refuse, before any computation, a folder a command writes inside OUT (``names``: relative paths such as
    ``learn`` or ``locked/sweep``) that is, or lies under, a symbolic link: a folder written as a set is
    swapped whole, and one that leads out of OUT would replace a folder outside --out."""
    out = Path(out)
    for name in names:
        p = out
        for part in Path(name).parts:
            p = p / part
            if p.is_symlink():
                raise BipedError(f"{p} is a symbolic link (to {shown(os.readlink(p))}); a folder inside --out "
                                 f"must not lead out of it: nothing was written: remove the link or choose "
                                 f"another --out")


def check_out(path, expect=(), allowed=None) -> Path:
    """Refuse, before any computation, an --out that cannot hold a run's outputs.

    OUT must be a folder or not exist yet; its nearest existing ancestor must be a writable folder
    (the outputs are staged beside OUT, so its parent must be writable even when OUT exists);
    no name in ``expect`` (the files the command writes) may be taken by a folder inside OUT; the
    names staged beside it (``.OUT.tmp-PID-XXXXXXXX``, ``.OUT.lock``) must fit a file name; given
    ``allowed`` (see :func:`refuse_foreign`), OUT holds nothing else. Creates nothing.
    """
    if Path(path).is_symlink() and not Path(path).exists():
        raise BipedError(f"--out {path} is a broken symbolic link")
    out = Path(path)
    staged = len(os.fsencode(f".{out_path(out).name}.tmp-{os.getpid()}-{'0' * 8}"))
    if staged > NAME_MAX:
        raise BipedError(f"the name of --out is too long ({staged} bytes with the staging suffix, at most "
                         f"{NAME_MAX}); choose a shorter --out than {shown(out.name)[:40]}...")
    if out.exists():
        if not out.is_dir():
            raise BipedError(f"--out {out} exists and is not a folder; choose another --out")
        for name in expect:
            if (out / name).is_dir() and not (out / name).is_symlink():
                raise BipedError(f"{out / name} is a folder where the output file {name} should go; "
                                 f"remove it or choose another --out")
    anc = out.parent
    while not anc.exists() and anc != anc.parent:
        if anc.is_symlink():
            raise BipedError(f"cannot create output folder {out}: {anc} is a broken symbolic link")
        anc = anc.parent
    if not anc.is_dir():
        raise BipedError(f"cannot create output folder {out}: {anc} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise BipedError(f"cannot write output folder {out}: {anc} is not writable")
    if out.exists() and not os.access(out, os.W_OK | os.X_OK):
        raise BipedError(f"output folder {out} is not writable")
    if allowed is not None:
        refuse_foreign(out_path(out), allowed)
    return out


def prepare_dir(out: Path) -> Path:
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BipedError(f"cannot create output folder {out}: {_why(exc)}") from None
    if not os.access(out, os.W_OK):
        raise BipedError(f"output folder {out} is not writable")
    return out


# --------------------------------------------------------------------------- temporaries and their debris
def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie (exited, not yet reaped) is gone for our purposes
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def _token() -> str:
    return f"{os.getpid()}-{secrets.token_hex(4)}"


def _staging_re(name: str) -> re.Pattern:
    return re.compile(rf"^\.{re.escape(name)}\.(tmp|old)-(\d+)-[0-9a-f]+$")


_FILE_TMP = re.compile(r"^\..+\.(\d+)-[0-9a-f]{8}\.tmp$")  # write_atomic's .NAME.PID-XXXXXXXX.tmp, nothing else


def _ours(p: Path, is_dir: bool) -> bool:
    """``p`` itself (a link is never followed) is a folder or regular file of this user: something we could have made."""
    try:
        st = os.lstat(p)
    except OSError:
        return False
    kind = stat.S_ISDIR(st.st_mode) if is_dir else stat.S_ISREG(st.st_mode)
    return kind and st.st_uid == os.geteuid()


def remove_debris(folder: Path) -> list[str]:
    """Remove, in ``folder`` (not a link), the temporaries ``.NAME.PID-XXXXXXXX.tmp`` of writers that are gone."""
    done: list[str] = []
    if folder.is_symlink() or not folder.is_dir():
        return done
    with contextlib.suppress(OSError):
        for p in folder.iterdir():
            m = _FILE_TMP.match(p.name)
            if m and _ours(p, False) and not _pid_alive(int(m.group(1))):
                with contextlib.suppress(OSError):
                    p.unlink()
                    done.append(f"removed {p.name}")
    return done


def _rmtree(p: Path) -> None:
    if p.is_dir() and not p.is_symlink():
        shutil.rmtree(p, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            p.unlink()


def clean_stale(out: Path) -> list[str]:
    """Remove what killed runs left beside and inside ``out``: staging folders and ``.NAME.PID-XXXX.tmp`` files.

    Only debris in our own name format, a regular file or folder (never a link) of this user, whose writer
    (the PID in its name) is gone is touched; a user's ``.notes.v2.tmp`` is not ours. A fallback swap killed between
    its two renames left OUT missing and the previous run under ``.OUT.old-PID-XXXX``: that is put back.
    Returns what was done, for tests and messages.
    """
    out = out_path(out)
    done: list[str] = []
    parent = out.parent
    if parent.is_dir():
        pat = _staging_re(out.name)
        found = []
        with contextlib.suppress(OSError):
            found = [(p, pat.match(p.name)) for p in parent.iterdir()]
        for p, m in found:
            if not m or not _ours(p, True) or _pid_alive(int(m.group(2))):
                continue
            if m.group(1) == "old" and not out.exists() and not out.is_symlink():
                with contextlib.suppress(OSError):
                    os.rename(p, out)
                    done.append(f"restored {out} from {p.name}")
                    continue
            _rmtree(p)
            done.append(f"removed {p.name}")
    for d in (out, out / "series"):
        done += remove_debris(d)
    return done


def is_debris(name: str) -> bool:
    """A temporary file name of ours (never part of a finished output)."""
    return bool(_FILE_TMP.match(name))


# --------------------------------------------------------------------------- writing
def _write_fd(fd: int, raw: bytes) -> None:
    view = memoryview(raw)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _write_file(path: Path, raw: bytes) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)
    try:
        _write_fd(fd, raw)
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def write_atomic(path: Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` so that a reader sees the old file or the whole new one.

    A failure (disk full, a folder in the way) is a BipedError; the old file is unchanged.
    """
    path = Path(path)
    raw = text_bytes(data)
    tmp = path.parent / f".{path.name}.{_token()}.tmp"
    try:
        if path.is_dir() and not path.is_symlink():
            raise IsADirectoryError(errno.EISDIR, "a folder is in the way", str(path))
        _write_file(tmp, raw)
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise BipedError(f"cannot write {path}: {_why(exc)}; the previous file is unchanged") from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2); False where the system or filesystem cannot."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _link_tree(src: Path, dst: Path) -> None:
    """Carry ``src`` over to ``dst`` by hard links (a copy where links are impossible); skips debris."""
    if src.is_dir() and not src.is_symlink():
        dst.mkdir()
        for p in src.iterdir():
            if not is_debris(p.name):
                _link_tree(p, dst / p.name)
        return
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError as exc:
        if exc.errno not in (errno.EXDEV, errno.EPERM, errno.EMLINK, errno.ENOTSUP, errno.EOPNOTSUPP):
            raise
        shutil.copy2(src, dst, follow_symlinks=False)


def write_set(out, files: dict[str, bytes | str], keep=(), known=()) -> None:
    """Write one run's files as a set: staged in ``.OUT.tmp-PID-XXXX``, then swapped in for the old OUT.

    ``keep``: entries of the old OUT carried into the new one (the sweep's store). ``known``: the
    names this command may have written before (outputs of older runs, replaced); any other entry
    in OUT is refused rather than deleted, so a mistyped --out (a results root, a home folder)
    loses nothing. A failure is one BipedError and the previous OUT is unchanged.
    """
    names = set(files)
    check_out(out, expect=sorted(names))
    out = out_path(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BipedError(f"cannot create output folder {out}: {_why(exc)}") from None
    clean_stale(out)
    refuse_foreign(out, names | set(keep) | set(known))
    tmp = out.parent / f".{out.name}.tmp-{_token()}"
    swapped = False
    try:
        os.mkdir(tmp)
        for name, data in files.items():
            _write_file(tmp / name, text_bytes(data))
        for name in keep:
            if (out / name).exists():
                _link_tree(out / name, tmp / name)
        _fsync_dir(tmp)
        if out.is_dir():
            if _exchange(tmp, out):
                swapped = True  # tmp now holds the old run
            else:  # two renames; a kill in between is repaired by clean_stale (the old run comes back)
                old = out.parent / f".{out.name}.old-{_token()}"
                os.rename(out, old)
                try:
                    os.rename(tmp, out)
                except BaseException:
                    os.rename(old, out)
                    raise
                swapped = True
                _rmtree(old)
        else:
            os.rename(tmp, out)
            swapped = True
        _fsync_dir(out.parent)
    except OSError as exc:
        if not swapped:
            _rmtree(tmp)
            raise BipedError(f"cannot write {out}: {_why(exc)}; the previous outputs are unchanged") from None
    finally:
        _rmtree(tmp)  # the staging folder, or after the swap the old run


# --------------------------------------------------------------------------- one lock per output folder
_HELD: dict[str, list] = {}  # lock path -> [fd, depth]


def lock_path(out: Path) -> Path:
    out = out_path(out)
    return out.parent / f".{out.name}.lock"


def _holder(fd: int) -> dict:
    try:
        raw = os.pread(fd, 65536, 0)
        return json.loads(raw.decode()) if raw.strip() else {}
    except (OSError, ValueError):
        return {}


def command_line() -> str:
    """This process's command line as typed (``python -m bipedcli perturb sweep ...``), shortened."""
    try:
        with open("/proc/self/cmdline", "rb") as fh:
            argv = [a.decode(errors="replace") for a in fh.read().split(b"\0") if a]
    except OSError:
        argv = [sys.executable, *sys.argv]
    if not argv:
        argv = [sys.executable, *sys.argv]
    line = " ".join([Path(argv[0]).name, *argv[1:]]).replace("\n", " ")
    return line if len(line) <= 300 else line[:297] + "..."


def _mkdirs_nofollow(folder: Path) -> None:
    """Create ``folder`` and its missing ancestors one by one; an existing one must be a folder (a dangling link is refused)."""
    folder = Path(os.path.abspath(folder))
    missing = []
    while not os.path.lexists(folder):
        missing.append(folder)
        folder = folder.parent
    if not folder.is_dir():
        raise BipedError(f"cannot create {missing[-1] if missing else folder}: {folder} is not a folder")
    for d in reversed(missing):
        try:
            os.mkdir(d, 0o777)
        except FileExistsError:
            pass
        st = os.lstat(d)
        if not stat.S_ISDIR(st.st_mode):
            raise BipedError(f"cannot create {d}: something else than a folder appeared there")


def _open_lock_file(path: Path) -> int:
    """Open (create) the lock file without following a symbolic link; it must be a regular file of one link."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW | os.O_NONBLOCK, 0o666)
    except OSError as exc:
        if exc.errno == errno.ELOOP or os.path.islink(path):
            raise BipedError(f"the lock file {path} is a symbolic link; remove it (it is not ours)") from None
        raise
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode) or st.st_nlink > 1:
        os.close(fd)
        what = "not a regular file" if not stat.S_ISREG(st.st_mode) else "a file with other hard links"
        raise BipedError(f"the lock file {path} is {what}; remove it (it is not ours)")
    return fd


def _same_lock_file(path: Path, fd: int) -> bool:
    """``path`` (not followed if a link) is still the file open as ``fd``."""
    try:
        a, b = os.lstat(path), os.fstat(fd)
    except FileNotFoundError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def _unlink_if_same(path: Path, fd: int) -> None:
    with contextlib.suppress(OSError):
        if _same_lock_file(path, fd):
            os.unlink(path)  # unlink never follows a link


def _open_locked(path: Path, fingerprint: str, out: Path, wait: bool, echo) -> int:
    """Open and flock ``path``; returns the descriptor. See :func:`folder_lock`."""
    announced = False
    empty_tries = 0
    while True:
        fd = _open_lock_file(path)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                info = _holder(fd)
                if not info and empty_tries < 100:  # a holder between taking the lock and writing its record
                    empty_tries += 1
                    os.close(fd)
                    time.sleep(0.05)
                    continue
                pid = info.get("pid")
                if isinstance(pid, int) and not _pid_alive(pid):
                    time.sleep(0.2)  # the record of a killed holder, still there after a new holder could write
                    if _holder(fd).get("pid") != pid:
                        os.close(fd)
                        continue
                    # its holder is gone but something it started still has the descriptor: a new lock file
                    _unlink_if_same(path, fd)
                    os.close(fd)
                    continue
                cmd = str(info.get("command", "unknown command"))
                who = f"PID {pid if pid is not None else '?'} ({cmd if len(cmd) <= 80 else cmd[:77] + '...'})"
                if info.get("fingerprint") != fingerprint or not wait:
                    same = "the same" if info.get("fingerprint") == fingerprint else "a different"
                    raise BipedError(f"{out} is in use with {same} config by {who}; wait for it to finish or "
                                     f"choose another --out")
                if not announced:
                    (echo or (lambda m: print(m, file=sys.stderr, flush=True)))(
                        f"waiting for {who}, which is writing {out} with the same config")
                    announced = True
                fcntl.flock(fd, fcntl.LOCK_EX)
            same_file = _same_lock_file(path, fd)
            if not same_file:  # replaced while we waited: lock the file that is there now
                os.close(fd)
                continue
            rec = {"pid": os.getpid(), "command": command_line(),
                   "fingerprint": fingerprint,
                   "since_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(rec).encode(), 0)
            return fd
        except BaseException:
            with contextlib.suppress(OSError):
                os.close(fd)
            raise


@contextlib.contextmanager
def folder_lock(out, fingerprint: str, wait: bool = True, echo=None):
    """Hold the lock of output folder ``out`` (``.OUT.lock`` beside it: the folder itself is swapped).

    Busy with another fingerprint: BipedError naming the holder's PID and command. Busy with the same
    fingerprint: wait for it (``wait``) or refuse. The lock is an ``flock``, released by the kernel
    when its holder dies, so a killed run's lock is simply taken over; one still held after its
    holder's PID is gone (by a leftover child) is replaced by a new lock file. Re-entrant within
    one process.
    """
    out = Path(out)
    path = lock_path(out)
    key = os.path.abspath(path)
    if key in _HELD:
        _HELD[key][1] += 1
        try:
            yield
        finally:
            _HELD[key][1] -= 1
        return
    try:
        _mkdirs_nofollow(path.parent)
        fd = _open_locked(path, fingerprint, out, wait, echo)
    except OSError as exc:
        raise BipedError(f"cannot lock output folder {out}: {_why(exc)}") from None
    _HELD[key] = [fd, 1]
    try:
        yield
    finally:
        del _HELD[key]
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
        os.close(fd)  # releases the flock


def close_inherited_locks() -> None:
    """In a forked child (a pool worker): drop the parent's lock descriptors without unlocking them."""
    for fd, _ in list(_HELD.values()):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD.clear()


# --------------------------------------------------------------------------- signals
class Terminated(SystemExit):
    """SIGTERM or SIGHUP arrived: unwinds like Ctrl-C (``finally`` blocks run), exit status 128 + signal."""

    def __init__(self, signum: int):
        super().__init__(128 + signum)
        self.signum = signum

    def __str__(self) -> str:
        return f"terminated by {signal.Signals(self.signum).name}"


def _raise_terminated(signum, frame):
    raise Terminated(signum)


@contextlib.contextmanager
def terminate_on_signals(signals=(signal.SIGTERM, signal.SIGHUP)):
    """Within: SIGTERM/SIGHUP raise :class:`Terminated` in the main thread. A no-op in other threads."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {}
    for s in signals:
        if signal.getsignal(s) is _raise_terminated:
            continue  # nested: the outer one restores
        old[s] = signal.signal(s, _raise_terminated)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


@contextlib.contextmanager
def stage_guard(out, fingerprint: str, expect=(), echo=None, allowed=None):
    """What every stage runs inside: --out checked (``allowed``: see :func:`refuse_foreign`), its lock held,
    debris of killed runs removed, signals caught."""
    out = Path(out)
    check_out(out, expect=expect, allowed=allowed)
    with terminate_on_signals(), folder_lock(out, fingerprint, echo=echo):
        clean_stale(out)
        yield out
