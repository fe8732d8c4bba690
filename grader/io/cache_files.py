"""The disk cache's folders and files: where they are, whether they can be trusted, how an
entry is read and written, how big a folder may grow.

The entries themselves are array_cache.py's (arrays: geometry, scene state, colour
values) and toml_cache.py's (parsed TOML).  This module needs nothing but the standard
library, so that the command line can tell a worker where the cache is (isolation/spawn.py
pins it before the worker's XDG_CACHE_HOME is made private) and read parsed TOML without
importing NumPy.
"""
from __future__ import annotations

import hmac
import os
import secrets
import stat
import tempfile
from collections.abc import Mapping
from pathlib import Path

KINDS = ("geometry", "scenes", "colour", "toml")  # one folder each
# Per folder.  Grading the submission corpus of all five built-in labs filled ``scenes/`` with
# about 255 MB (warm state, mistakes' renders, probes' colours), so 256 pruned a course's
# own working set while it graded.
DEFAULT_LIMIT_MB = 512
_pruned: set = set()  # the folders this process has pruned


def _absolute(value: str | None) -> Path | None:
    """``value`` as a folder when it is an absolute path, else None: the XDG Base Directory
    specification says a relative ``XDG_CACHE_HOME`` is invalid and must be ignored, and a
    relative one (or ``HOME=.``) would put the cache wherever the command runs, such as inside
    the student's folder (``cd student && glgrade check lab .``), whose files would then be read
    as the grader's own renders."""
    return Path(value) if value and os.path.isabs(value) else None


def _home(environ: Mapping[str, str]) -> Path | None:
    """``$HOME`` when absolute, else the password database's home (what POSIX shells use when
    ``HOME`` is unset), else None."""
    home = _absolute(environ.get("HOME"))
    if home is not None:
        return home
    try:
        import pwd

        return _absolute(pwd.getpwuid(os.geteuid()).pw_dir)
    except (ImportError, KeyError):
        return None


def cache_root(environ: Mapping[str, str] | None = None) -> Path | None:
    """The cache's folder under ``environ`` (default: this process's), or None when the cache is off
    (or no absolute folder for it is known).  Whether the folder may be trusted is ``root_problem``'s."""
    environ = os.environ if environ is None else environ
    env = environ.get("GLGRADE_CACHE_DIR")
    if env is not None and env.strip().lower() in ("", "off", "0", "none"):
        return None
    if env:  # chosen by whoever runs glgrade: a relative one is taken from the current folder
        return Path(os.path.abspath(os.path.expanduser(env)))
    xdg = _absolute(environ.get("XDG_CACHE_HOME"))
    if xdg is not None:
        return xdg / "glgrade"
    home = _home(environ)
    return None if home is None else home / ".cache" / "glgrade"


# Folders whose files a submission controls (a batch's --out with its unpacked work/, a
# submission folder): a cache inside one, or holding one, is never used, since files that
# grading itself unpacked are owned by the grader and would pass every privacy test.
_excluded: list[str] = []
_verdicts: dict[str, str | None] = {}  # root -> root_problem's answer under today's exclusions, per process
_MAX_SYMLINKS = 40  # as Linux's path resolution


def exclude(folder: str | os.PathLike) -> None:
    """Never use a cache root inside ``folder`` or holding it (a submission, a batch's output)."""
    real = os.path.realpath(folder)
    if real not in _excluded:
        _excluded.append(real)
        _verdicts.clear()  # judged again under the new exclusion
        _secret.clear()


def _trusted_owner(st: os.stat_result) -> bool:
    return st.st_uid in (0, os.geteuid())


def _walk_problem(root: Path) -> tuple[str | None, str]:
    """Resolve ``root`` one component at a time, as the kernel would, checking each folder on
    the way (as OpenSSH's StrictModes checks ``~/.ssh`` and its parents): owned by this user or
    root, and writable by nobody else unless it is sticky (like /tmp: others may add names there
    but not replace or remove ours).  A symlink on the way must be owned by this user or root;
    one another user owns could send the cache anywhere.  Returns (the problem or None, the
    resolved path, as far as it exists)."""
    pending = [c for c in str(root).split("/") if c]
    current = "/"
    links = 0
    while True:
        try:
            st = os.lstat(current)
        except FileNotFoundError:  # the rest does not exist yet: made private
            return None, os.path.normpath(os.path.join(current, *pending))
        except OSError as exc:
            return f"{current} cannot be examined ({exc.strerror or exc})", current
        if not stat.S_ISDIR(st.st_mode):
            return f"{current} is not a folder", current
        if not _trusted_owner(st):
            return f"{current} belongs to another user (uid {st.st_uid}), who could replace the cache", current
        if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH) and not st.st_mode & stat.S_ISVTX:
            who = "others" if st.st_mode & stat.S_IWOTH else "its group"
            return f"{current} is writable by {who}, who could replace the cache", current
        if not pending:
            return None, current
        name = pending.pop(0)
        if name == ".":
            continue
        if name == "..":
            current = os.path.dirname(current)
            continue
        candidate = os.path.join(current, name)
        try:
            lst = os.lstat(candidate)
        except FileNotFoundError:
            return None, os.path.normpath(os.path.join(candidate, *pending))
        except OSError as exc:
            return f"{candidate} cannot be examined ({exc.strerror or exc})", candidate
        if stat.S_ISLNK(lst.st_mode):
            links += 1
            if links > _MAX_SYMLINKS or not _trusted_owner(lst):
                return (f"{candidate} is a symlink that another user (uid {lst.st_uid}) made" if links <= _MAX_SYMLINKS
                        else f"{candidate}: too many symlinks"), candidate
            try:
                target = os.readlink(candidate)
            except OSError as exc:
                return f"{candidate} cannot be read ({exc.strerror or exc})", candidate
            pending[:0] = [c for c in target.split("/") if c]
            if target.startswith("/"):
                current = "/"
            continue
        current = candidate


def _folder_problem(folder: Path) -> tuple[str | None, str]:
    """``_walk_problem`` of ``folder``, then whether it lies inside or above a folder whose files
    a submission controls; (the problem or None, the resolved path)."""
    problem, real = _walk_problem(Path(os.path.abspath(folder)))
    if problem is None:
        for excluded in _excluded:
            common = os.path.commonpath([real, excluded])
            if common == excluded:
                return f"it is inside {excluded}, whose files a submission controls", real
            if common == real:
                return f"it holds {excluded}, whose files a submission controls", real
    return problem, real


def root_problem(root: Path | None = None) -> str | None:
    """Why the cache root (default: this process's) may not be trusted, or None when it may:
    its folders (``_walk_problem``), its place among submissions' files, and the install's
    secret (``secret_problem``), without which no entry can be trusted.  Computed once per
    process for a root (and again after each new exclusion): a folder that passed could only be
    changed by this user or root."""
    root = cache_root() if root is None else root
    if root is None:
        return None
    key = str(root)
    if key not in _verdicts:
        problem, real = _folder_problem(root)
        _verdicts[key] = problem or secret_problem(real)
    return _verdicts[key]


# The install's secret: the key of every entry's HMAC.  The privacy rules above judge the
# folders glgrade is told of; a cache whose folders pass them can still hold files nobody
# meant as the grader's (a class unpacked by hand under the cache root, whose files are this
# user's).  A forger who can write entries cannot read this file, so cannot sign them.  It is
# kept apart from the cache (a secret inside the cache could be planted with the entries),
# in the state folder the XDG Base Directory specification names for such data.
SECRET_NAME = "cache-key"
SECRET_BYTES = 32
MAC_TAG = b"glgrade-mac-1 "  # an entry's first line: this tag, the HMAC-SHA256 in hex, a newline
_MAC_LINE = len(MAC_TAG) + 64 + 1
_secret: dict[str, bytes] = {}  # the secret's file -> its bytes, once read in this process


def state_dir(environ: Mapping[str, str] | None = None) -> Path | None:
    """Where the install's secret lives: ``$GLGRADE_STATE_DIR`` (a relative one taken from the
    current folder), else ``$XDG_STATE_HOME/glgrade``, else ``~/.local/state/glgrade``
    (relative XDG and HOME values ignored, as for the cache root)."""
    environ = os.environ if environ is None else environ
    env = environ.get("GLGRADE_STATE_DIR")
    if env:
        return Path(os.path.abspath(os.path.expanduser(env)))
    xdg = _absolute(environ.get("XDG_STATE_HOME"))
    if xdg is not None:
        return xdg / "glgrade"
    home = _home(environ)
    return None if home is None else home / ".local" / "state" / "glgrade"


def secret_problem(cache_real: str | None = None) -> str | None:
    """Why the install's secret may not be used (its folder fails the cache's own rules, it is
    inside the cache, or its file is not a private 0600 file of this user's), or None."""
    folder = state_dir()
    if folder is None:
        return "no folder for the install's secret is known (HOME is unset or relative)"
    problem, real = _folder_problem(folder)
    if problem is not None:
        return f"the folder of its secret, {folder}: {problem}"
    if cache_real is not None and os.path.commonpath([real, cache_real]) == cache_real:
        return f"the folder of its secret, {folder}, is inside the cache, where it could be planted with the entries"
    path = os.path.join(real, SECRET_NAME)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None  # made on first write
    except OSError as exc:
        return f"its secret {path} cannot be examined ({exc.strerror or exc})"
    if not stat.S_ISREG(st.st_mode):
        return f"its secret {path} is not a regular file"
    if st.st_uid != os.geteuid() or st.st_mode & 0o077:
        return (f"its secret {path} is not a private file of this user's (mode {stat.S_IMODE(st.st_mode):04o}, "
                f"uid {st.st_uid}): whoever can read it could sign forged entries; chmod 600 it, or delete it")
    return None


def install_secret(create: bool) -> bytes | None:
    """The install's secret (made, 0600 in a 0700 folder, when ``create`` and it does not exist),
    or None when there is none or it may not be trusted."""
    folder = state_dir()
    if folder is None:
        return None
    path = folder / SECRET_NAME
    if str(path) in _secret:  # judged and read once per process (and again after a new exclusion)
        return _secret[str(path)]
    if secret_problem() is not None:
        return None
    value = _read_secret(path)
    if value is None and create and not os.path.lexists(path):
        try:
            _make_private(folder)
            if secret_problem() is None:
                _write_secret(folder, path)
        except OSError:
            return None
        value = _read_secret(path)
    if value is not None:
        _secret[str(path)] = value
    return value


def _read_secret(path: Path) -> bytes | None:
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(f.fileno())
        if not stat.S_ISREG(st.st_mode) or st.st_uid != os.geteuid() or st.st_mode & 0o077:
            return None
        data = f.read(SECRET_BYTES + 1)
    return data if len(data) == SECRET_BYTES else None


def _write_secret(folder: Path, path: Path) -> None:
    """A new secret, whole or not at all: written to a temporary 0600 file and linked to its name,
    which fails when another process made it first (then theirs is used)."""
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-")  # mkstemp's files are 0600
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(secrets.token_bytes(SECRET_BYTES))
        try:
            os.link(tmp, path)
        except FileExistsError:
            pass
    finally:
        os.unlink(tmp)


def _mac(secret: bytes, name: str, payload: bytes) -> bytes:
    """HMAC-SHA256 over the entry's name (its key: an entry moved under another key fails) and content."""
    return hmac.new(secret, name.encode("utf-8", "surrogatepass") + b"\0" + payload, "sha256").hexdigest().encode()


def seal(name: str, payload: bytes, secret: bytes) -> bytes:
    """An entry's bytes: the MAC line, then ``payload``."""
    return MAC_TAG + _mac(secret, name, payload) + b"\n" + payload


def unseal(name: str, data: bytes, secret: bytes) -> bytes | None:
    """The payload of a sealed entry whose MAC is this install's for ``name``, else None."""
    if len(data) < _MAC_LINE or not data.startswith(MAC_TAG) or data[_MAC_LINE - 1:_MAC_LINE] != b"\n":
        return None
    payload = data[_MAC_LINE:]
    return payload if hmac.compare_digest(data[len(MAC_TAG):_MAC_LINE - 1], _mac(secret, name, payload)) else None


def trusted_root() -> Path | None:
    """The cache root when the cache is on and its folder may be trusted, else None."""
    root = cache_root()
    return None if root is None or root_problem(root) is not None else root


def cache_dir(kind: str) -> Path | None:
    """The folder of one kind of entry, or None when the cache is off or its root is not trusted."""
    if kind not in KINDS:
        raise ValueError(f"unknown cache kind {kind!r}")
    root = trusted_root()
    return None if root is None else root / kind


def is_private(st: os.stat_result) -> bool:
    """Owned by this user, and nobody else may write it: someone who could write an entry
    could change what a shader is graded against."""
    return st.st_uid == os.geteuid() and not (st.st_mode & (stat.S_IWGRP | stat.S_IWOTH))


def usable_folder(kind: str, create: bool) -> Path | None:
    """``kind``'s folder when it is a private directory (made so when ``create``), else None."""
    folder = cache_dir(kind)
    if folder is None:
        return None
    try:
        if create and _make_private(folder):
            # Judged while part of it did not exist: judged again now that it does (someone
            # else may have made a folder on the way first).
            _verdicts.clear()
            if cache_dir(kind) is None:
                return None
        st = os.lstat(folder)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or not is_private(st):
        return None
    return folder


def _make_private(folder: Path) -> bool:
    """``folder`` and every missing folder above it, each made 0700, which no umask widens
    (``mkdir(parents=True)`` gives the parents the umask's mode, and a group-writable parent
    would be refused next time); whether any was missing."""
    missing = []
    while not os.path.lexists(folder) and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    for path in reversed(missing):
        try:
            os.mkdir(path, 0o700)
        except FileExistsError:
            pass
    return bool(missing)


def read_entry(path: Path, max_bytes: int) -> bytes | None:
    """The content of the entry at ``path`` when it is a private regular file (no symlink
    followed) of at most ``max_bytes`` that did not change while read and carries this
    install's MAC for its name and content, else None.  A hit touches it: the entries used
    least recently are the first pruned."""
    secret = install_secret(create=False)
    if secret is None:
        return None
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode) or not is_private(st) or st.st_size > max_bytes:
                return None
            data = f.read(st.st_size + 1)
    except OSError:
        return None
    if len(data) != st.st_size:
        return None
    payload = unseal(path.name, data, secret)
    if payload is None:  # forged, damaged, or another install's: a miss, computed again
        return None
    try:
        os.utime(path)
    except OSError:
        pass
    return payload


def write_entry(folder: Path, name: str, data: bytes, suffix: str, prune_suffixes: tuple[str, ...] = ()) -> bool:
    """Write ``data`` as ``folder/name`` atomically (a temporary file renamed into place: a
    reader sees a whole entry or none); False, and no error, when it cannot be written.
    The first write of a process to a folder prunes it of entries ending in ``suffix`` (and
    in ``prune_suffixes``: an older format's).  The file is ``data`` sealed with this
    install's MAC (``seal``); without a secret nothing is written."""
    secret = install_secret(create=True)
    if secret is None:
        return False
    tmp = None
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".tmp-", suffix=suffix, delete=False) as f:
            tmp = f.name
            f.write(seal(name, data, secret))
        os.replace(tmp, folder / name)
    except OSError:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        return False
    if folder not in _pruned:  # once per process and folder: listing a full folder costs
        _pruned.add(folder)    # milliseconds, and one process adds a few megabytes at most
        prune(folder, (suffix, *prune_suffixes))
    return True


def limit_bytes() -> int:
    try:
        return max(1, int(float(os.environ.get("GLGRADE_CACHE_MB", DEFAULT_LIMIT_MB)) * 1024 * 1024))
    except ValueError:
        return DEFAULT_LIMIT_MB * 1024 * 1024


def prune(folder: Path, suffixes: tuple[str, ...], limit: int | None = None) -> int:
    """Remove the least recently used entries (files ending in one of ``suffixes``) while
    ``folder`` holds more than ``limit`` bytes (down to three quarters of it); the number removed."""
    limit = limit_bytes() if limit is None else limit
    entries = []
    try:
        with os.scandir(folder) as it:
            for e in it:
                if e.name.endswith(suffixes) and not e.name.startswith(".") and e.is_file(follow_symlinks=False):
                    st = e.stat(follow_symlinks=False)
                    entries.append((st.st_mtime_ns, st.st_size, e.path))
    except OSError:
        return 0
    total = sum(size for _, size, _ in entries)
    if total <= limit:
        return 0
    removed = 0
    for _, size, path in sorted(entries):
        if total <= limit * 3 // 4:
            break
        try:
            os.unlink(path)
        except OSError:
            continue
        total -= size
        removed += 1
    return removed
