"""How much address space the grader itself needs on this machine: measured, not assumed.

A ``--memory`` limit is the worker's RLIMIT_AS.  What the grader needs of it before any
student shader matters (Python, NumPy, trimesh and SciPy on a cold cache, the GL driver and
llvmpipe's threads, each thread's stack reserved) depends on the machine: more CPUs, more
llvmpipe threads.  A fixed floor was right for the machine it was measured on only; a limit
below the real need failed every student, correct ones included, as if their shaders had
crashed.  So the need is measured once per machine and install: a worker with no limit grades
the built-in lighting lab's reference, written as a student would submit it, from a cold cache
(glgrade's disk cache off: the most the grader itself loads), and the peak of its address
space (``VmPeak``) is read from /proc before it closes.  The limit a command accepts is that
peak plus ``MARGIN`` (a student's program, its diagnosis and the repair search compile more
than the reference does), rounded up to 64 MB.

The figure is kept in the install's state folder beside the secret that signs the cache
(io/cache_files.py), as an entry with that secret's MAC: a forged or damaged figure is a
miss, measured again.  It is keyed by what decides it: the CPUs this process may run on, the
machine's architecture, Python's and glgrade's versions and the Mesa and thread settings in
the environment.  Where it cannot be measured (no /proc, or no worker starts at all), the
need is ``FALLBACK_MB``, the floor measured on two CPUs, and the reference control of
sandbox.py still decides whose fault a failure under a limit is.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from ..io import cache_files

FORMAT = "glgrade-need-1"
SUFFIX = ".need"
MARGIN = 0.25  # of the reference's peak
ROUND_MB = 64
FALLBACK_MB = 1024  # a cold lighting-terms worker's need on 2 CPUs (it failed at 768, passed at 900)
MEASURE_LAB = "lighting-terms"
MEASURE_TIMEOUT_S = 300.0
_SETTINGS = ("LP_", "GALLIVM_", "MESA_", "GALLIUM_", "OPENBLAS_", "OMP_", "MKL_")


@dataclass(frozen=True)
class Need:
    """The address space (MB) a limit must leave the grader, and where the figure comes from."""

    mb: int
    peak_mb: Optional[float]  # the reference's measured peak; None: not measured (the fallback)
    how: str  # a sentence for the teacher: measured when and how, or why not


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def machine_key(environ: Optional[dict] = None) -> str:
    from .. import __version__

    environ = os.environ if environ is None else environ
    settings = sorted((k, v) for k, v in environ.items() if k.startswith(_SETTINGS))
    text = json.dumps([FORMAT, _cpus(), os.cpu_count(), platform.machine(), sys.version, __version__, settings])
    return hashlib.sha256(text.encode()).hexdigest()[:40]


def need_from_peak(peak_mb: float) -> int:
    return int(math.ceil(peak_mb * (1 + MARGIN) / ROUND_MB) * ROUND_MB)


def _peak_mb(pid: int) -> Optional[float]:
    try:
        with open(f"/proc/{pid}/status", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("VmPeak:"):
                    return int(line.split()[1]) / 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def measure_peak_mb(environ: Optional[dict] = None) -> Optional[float]:
    """The peak address space (MB) of a worker with no limit that grades the built-in lighting
    lab's reference from a cold cache; None when it cannot be measured."""
    from ..grading.reference_submission import write_submission
    from ..io.labs import find_lab
    from .sandbox import GraderError, WorkerProcess, make_job
    from ..model.request import GradingRequest

    env = {**(os.environ if environ is None else environ), "GLGRADE_CACHE_DIR": "off"}
    with tempfile.TemporaryDirectory(prefix="glgrade-need-") as tmp:
        try:
            lab = find_lab(MEASURE_LAB)
            folder = write_submission(lab, Path(tmp) / "reference")
        except Exception:  # noqa: BLE001 - no built-in lab to measure with (a broken install): not measurable
            return None
        worker = WorkerProcess(memory_mb=0, env=env)
        try:
            outcome = worker.run(make_job(GradingRequest.of(lab, include_hidden=True, seed=0, diagnose=False), folder),
                                 MEASURE_TIMEOUT_S)
            if outcome.result is None or worker.proc is None:
                return None
            return _peak_mb(worker.proc.pid)
        except GraderError:
            return None
        finally:
            worker.close()


def _stored(folder: Path, name: str, key: str) -> Optional[float]:
    data = cache_files.read_entry(folder / name, 4096)
    if data is None:
        return None
    try:
        entry = json.loads(data)
    except ValueError:
        return None
    peak = entry.get("peak_mb") if isinstance(entry, dict) else None
    if entry.get("format") != FORMAT or entry.get("key") != key or type(peak) not in (int, float):
        return None
    return float(peak) if math.isfinite(peak) and peak > 0 else None


def grader_need(environ: Optional[dict] = None, measure=measure_peak_mb) -> Need:
    """The address space a ``--memory`` limit must leave the grader on this machine: kept from an
    earlier measurement, else measured now (one reference grade, some seconds) and kept."""
    key = machine_key(environ)
    name = f"{key}{SUFFIX}"
    folder = cache_files.state_dir()
    usable = folder is not None and cache_files.install_secret(create=True) is not None
    if usable:
        peak = _stored(folder, name, key)
        if peak is not None:
            return Need(need_from_peak(peak), peak, f"measured on this machine ({_cpus()} CPUs), kept in {folder}")
    peak = measure(environ)
    if peak is None:
        return Need(FALLBACK_MB, None, "not measurable here (no /proc, or no grading worker starts); "
                                       "the floor measured on 2 CPUs")
    if usable:
        data = json.dumps({"format": FORMAT, "key": key, "peak_mb": peak}).encode()
        cache_files.write_entry(folder, name, data, SUFFIX)
    return Need(need_from_peak(peak), peak, f"measured on this machine ({_cpus()} CPUs)")
