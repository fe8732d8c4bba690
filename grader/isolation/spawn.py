"""Starting a grading worker's process: its command line, environment and limits.

Apart from sandbox.py (the protocol and the verdicts) so that it needs nothing but the
standard library: the console script starts a worker with it before importing the CLI
(grader/launcher.py), and the worker's imports and GL context then overlap the CLI's.
Why the worker runs isolated (``python -I``, a private folder, a scrubbed
environment) is sandbox.py's docstring.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

from ..io.cache_files import cache_root, root_problem, state_dir

DEFAULT_MEMORY_MB = 4096
# The worker's environment unless the caller sets these.  Every submission is a new
# shader, so llvmpipe JIT-compiles it at its first draw: that was most of a warm regrade
# after an edit and about half of a submission's time in a batch.  Without LLVM's
# optimisation passes and with its fastest code generator (GALLIVM_PERF=nopt) a Phong
# program's first draw takes 35-45 ms instead of 85-90; its full 128x128 draws take as long
# as before.  4-wide vectors instead of the CPU's 8-wide AVX ones make smaller code that
# compiles faster again and draws as fast at this size.  With both, the renders of every
# check of every lab are bit-identical (tests/speed/test_worker_env.py; when this changed,
# every catalogue mistake's too, and every result of the submission corpus but the NaN
# count of a shader whose output is never written, which is undefined).  Mesa ignores a name
# it does not know without a word: "no_opt", set here before, did nothing; a test now
# asks Mesa for its list.
#
# OPENBLAS_NUM_THREADS=1: NumPy's OpenBLAS starts a thread per CPU at import, each reserving
# address space, and when the memory limit refuses one it spins instead of failing: a worker
# under --memory 768 with a cold cache hung until the timeout (121 s) instead of failing in
# 2 s, and needed 1000 MB instead of 900.  The worker's matrices are tiny (BLAS never
# threads them), so one thread computes the same numbers.
WORKER_ENV = {"GALLIVM_PERF": "nopt", "LP_NATIVE_VECTOR_WIDTH": "128", "OPENBLAS_NUM_THREADS": "1"}
# Mesa's shader cache, off in every worker whatever the caller sets (worker_environment);
# MESA_GLSL_CACHE_DISABLE is the name older Mesa reads.
SHADER_CACHE_OFF = {"MESA_SHADER_CACHE_DISABLE": "true", "MESA_GLSL_CACHE_DISABLE": "true"}

# "k/n": the worker is the k-th (from 0) of n that the batch's executor runs at once, which
# lets them share drawing that each would otherwise repeat (GradingSession.mutant_renders).
SLOT_ENV = "GLGRADE_WORKER_SLOT"


def slotted(env: dict | None, n: int) -> list[dict]:
    """The environments of ``n`` workers started together: ``env`` (default os.environ), each
    told its place among them, so that they share the drawing they all need
    (GradingSession.mutant_renders)."""
    base = dict(os.environ if env is None else env)
    return [{**base, SLOT_ENV: f"{i}/{n}"} for i in range(n)]


def worker_slot(env: dict) -> tuple[int, int]:
    """(k, n) of SLOT_ENV in ``env``; (0, 1) where it is unset or not k/n with 0 <= k < n."""
    k, _, n = env.get(SLOT_ENV, "").partition("/")
    if k.isdigit() and n.isdigit() and int(k) < int(n):
        return int(k), int(n)
    return 0, 1


# The folder that holds this ``grader`` package (a checkout's root, or site-packages).
PACKAGE_PARENT = Path(__file__).resolve().parents[2]
# Runs the worker's main() with nothing but the stdlib, site-packages and PACKAGE_PARENT
# on the path; argv[1] is PACKAGE_PARENT.
_BOOTSTRAP = ("import sys; sys.path.insert(0, sys.argv.pop(1)); "
              "from grader.isolation.worker import main; sys.exit(main())")


def worker_command() -> list[str]:
    """The worker's command line: isolated mode, unbuffered, the package by absolute path."""
    return [sys.executable, "-I", "-u", "-c", _BOOTSTRAP, str(PACKAGE_PARENT)]


def worker_environment(base: dict | None, private_dir: Path) -> dict:
    """``base`` (default: ours) without ``PYTHON*`` variables, paths made absolute, Mesa's
    shader cache off: a student's shaders are not written under ~/.cache, and one
    submission's cached binaries cannot serve another's."""
    env = {k: v for k, v in (os.environ if base is None else base).items() if not k.upper().startswith("PYTHON")}
    if env.get("GLGRADE_ROOT"):  # the worker runs elsewhere: a relative root would move
        env["GLGRADE_ROOT"] = str(Path(env["GLGRADE_ROOT"]).expanduser().resolve())  # as cli.main() does
    for name, value in WORKER_ENV.items():
        env.setdefault(name, value)
    # glgrade's own disk cache (io/array_cache.py: scene geometry and warm scene state;
    # io/toml_cache.py: parsed lab and scene files; no student data) stays the caller's:
    # pinned here, before XDG_CACHE_HOME is made private, or every worker would start cold.
    env["GLGRADE_CACHE_DIR"] = pinned_cache(env)
    state = state_dir(env)  # the install's secret, which signs the cache's entries, likewise
    if state is not None:
        env["GLGRADE_STATE_DIR"] = str(state)
    env.update(SHADER_CACHE_OFF)
    env["XDG_CACHE_HOME"] = str(private_dir / "cache")  # whatever else caches, it stays private
    env["TMPDIR"] = str(private_dir / "tmp")
    return env


def pinned_cache(env: dict) -> str:
    """The GLGRADE_CACHE_DIR a worker started with ``env`` gets: the cache root resolved, or
    ``off`` when there is none or it may not be trusted (cache_files.root_problem: a folder
    others could write on the way, or one a submission's files fill)."""
    root = cache_root(env)
    if root is None or root_problem(root) is not None:
        return "off"
    return str(root.resolve())


def child_limits(mb: int, parent_pid: int):
    """preexec for the worker: its own process group, a memory limit, no core
    dumps, and (Linux) SIGKILL when the parent dies, so that a killed batch
    leaves no worker spinning in a student's shader."""

    def apply() -> None:
        import ctypes
        import resource

        os.setsid()  # its own process group, so a kill takes any grandchildren too
        if mb:
            limit = mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        if sys.platform.startswith("linux"):
            try:
                ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
            except (OSError, AttributeError):
                pass
            if os.getppid() != parent_pid:  # the parent died before prctl took effect
                os._exit(1)

    return apply


class StartedWorker:
    """A worker process just started: not yet known to be ready.  A plain class: this
    module is imported before the worker starts, and dataclasses and typing were 18 ms
    of that."""

    __slots__ = ("proc", "private", "stderr", "memory_mb", "env", "cache")

    def __init__(self, proc: subprocess.Popen, private: Path, stderr, memory_mb: int, env: dict | None,
                 cache: str):
        self.proc = proc
        self.private = private  # its working folder, cache and TMPDIR (cwd/, cache/, tmp/)
        self.stderr = stderr  # a temporary binary file
        self.memory_mb = memory_mb
        self.env = env
        self.cache = cache  # the GLGRADE_CACHE_DIR it was given


# Where a worker's sandbox can be made (child_limits: setsid, rlimits); not on native Windows.
POSIX = os.name == "posix"


def start_worker(memory_mb: int = DEFAULT_MEMORY_MB, env: dict | None = None) -> StartedWorker:
    """Start a worker without waiting for it (``env``: the base environment, default ours)."""
    if not POSIX:
        # Native Windows: no process groups or limits for the sandbox (child_limits), and no EGL
        # to draw with; the student is told where glgrade runs (WSL2), not shown a traceback.
        from ..model.errors import GLUnavailableError
        from ..model.systems import other_system_hint

        raise GLUnavailableError(other_system_hint(sys.platform) or "glgrade's grading worker needs a POSIX "
                                 "system (Linux, or WSL2 on Windows)")
    stderr = tempfile.TemporaryFile()
    private = Path(tempfile.mkdtemp(prefix="glgrade-worker-"))
    for sub in ("cwd", "cache", "tmp"):
        (private / sub).mkdir()
    child_env = worker_environment(env, private)
    proc = subprocess.Popen(
        worker_command(), cwd=private / "cwd",
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr,
        preexec_fn=child_limits(memory_mb, os.getpid()),
        env=child_env,
    )
    return StartedWorker(proc, private, stderr, memory_mb, env, child_env["GLGRADE_CACHE_DIR"])


_early: list[StartedWorker] = []
_early_lock = threading.Lock()  # the executor's feeding threads take theirs at once


def start_early(count: int = 0) -> None:
    """Start this process's first workers now, with the defaults, for ``take_early``: one as
    ``check`` starts it (``count`` 0), or ``count`` as a batch's executor starts them, each
    told its slot (``slotted``).  Those nobody takes (a usage error ends the command
    first, the batch has fewer submissions than workers) are removed at exit."""
    if _early:
        return
    import atexit

    envs = [None] if count == 0 else slotted(None, count)
    _early.extend(start_worker(env=env) for env in envs)
    atexit.register(_discard_untaken)


def _discard_untaken() -> None:
    while _early:
        discard(_early.pop())


def take_early(memory_mb: int, env: dict | None) -> StartedWorker | None:
    """A worker ``start_early`` started, when one was started as asked now (the same limit,
    environment and cache: a cache trusted then may since have been found to hold the
    submission, cache_files.exclude); None otherwise, and then every early worker is discarded:
    the command was started otherwise than with the defaults they were started with."""
    with _early_lock:
        for early in list(_early):
            if ((early.memory_mb, early.env) == (memory_mb, env) and early.proc.poll() is None
                    and early.cache == pinned_cache(dict(os.environ if env is None else env))):
                _early.remove(early)
                return early
        _discard_untaken()
        return None


def usable_cpus() -> int:
    """The CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not Linux
        return max(1, os.cpu_count() or 1)


def kill_process(proc: subprocess.Popen) -> None:
    """SIGKILL a worker and its process group (a shader's driver threads, anything it
    started), reap it and close our ends of its pipes."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            proc.kill()
    proc.wait()
    for stream in (proc.stdin, proc.stdout):
        try:
            stream.close()
        except OSError:
            pass


def discard(started: StartedWorker) -> None:
    """Kill a started worker that will not be used and remove its private folder."""
    import shutil

    kill_process(started.proc)
    started.stderr.close()
    shutil.rmtree(started.private, ignore_errors=True)
