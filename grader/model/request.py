"""One grading request: what is graded and how, asked once and carried as it is.

A command reads its options once (``commands/options.py``'s ``grading_options``
decorator) into ``GradingOptions``; the lab named on the command line is loaded,
through the interface profile asked for, once (``io/labs.py``'s ``resolve_request``),
which makes the ``GradingRequest``: the options with the lab they grade.  That one
object goes down every corridor: the check and watch commands, the batch and its
executors (local and Dask), the platforms, the worker's protocol and the session,
whose lab graders read what they need of it.  Nothing below the commands takes the
options one by one, so an option added here reaches the worker without touching the
functions in between.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Optional

from .lab import LabSpec

# The grading limits' defaults; the memory one is isolation/spawn.py's too (the launcher reads it
# before any of the model is imported; tests/isolation hold the two equal), which says why so much.
DEFAULT_TIMEOUT_S = 60.0
DEFAULT_MEMORY_MB = 4096


@dataclass(frozen=True, kw_only=True)
class WorkerLimits:
    """The grading process's wall-clock limit per submission and its address space (0: none)."""

    timeout: float = DEFAULT_TIMEOUT_S
    memory_mb: int = DEFAULT_MEMORY_MB

    def describe(self) -> str:
        return (f"memory {self.memory_mb} MB, timeout {self.timeout:g} s" if self.memory_mb
                else f"no memory limit, timeout {self.timeout:g} s")


@dataclass(frozen=True, kw_only=True)
class GradingOptions:
    """How to grade, as asked (before the lab is loaded).

    ``seed``: the hidden checks' variations (None: the command's rule: none for the visible
    checks, a fixed one for a local run with hidden checks, the folder's or a random one for a
    batch or a platform); ``artifacts``: the folder the checks' pictures go to (None: none),
    ``passed_images`` False for the failed checks' pictures only; ``repair_budget``: seconds of
    repair search (None: the check command's default; 0: none); ``show_edits``: verified repairs
    carry the edited code (a teacher's view); ``renderer``: ``software`` or ``native`` (None:
    this process's choice); ``language``: the reports' language (None: the lab's, else the
    locale's)."""

    interface: Optional[str] = None  # --interface NAME|FILE (None: the lab's own profile)
    include_hidden: bool = False
    seed: Optional[int] = None
    limits: WorkerLimits = WorkerLimits()
    diagnose: bool = True
    images: bool = False  # the checks' pictures are wanted (where: ``artifacts``, chosen by whoever owns a folder)
    artifacts: Optional[Path] = None
    passed_images: bool = True
    repair_budget: Optional[float] = None
    show_edits: bool = False
    renderer: Optional[str] = None
    language: Optional[str] = None

    def option_values(self) -> dict[str, Any]:
        """Every option by name (GradingRequest's lab left out): to make a request of options."""
        return {f.name: getattr(self, f.name) for f in fields(GradingOptions)}


@dataclass(frozen=True, kw_only=True)
class GradingRequest(GradingOptions):
    """The options with the lab they grade, loaded through the interface profile asked for."""

    lab: LabSpec

    @classmethod
    def of(cls, lab: LabSpec, options: Optional[GradingOptions] = None, **changes: Any) -> "GradingRequest":
        """A request grading ``lab`` (already loaded) with ``options`` (default: the defaults) and ``changes``."""
        values = (options or GradingOptions()).option_values()
        values.update(changes)
        return cls(lab=lab, **values)

    @property
    def checks(self):
        """The lab's checks this request grades: every one with the hidden checks, else the visible ones."""
        return self.lab.checks if self.include_hidden else self.lab.visible_checks()

    @property
    def max_score(self) -> float:
        return float(sum(c.points for c in self.checks))
