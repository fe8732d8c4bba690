"""Labs and their checks, as loaded from labs/<id>/lab.toml."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Optional

from .interface import InterfaceProfile

TERMS = ("full", "ambient", "diffuse", "specular", "emission")


@dataclass(frozen=True)
class Tolerance:
    """Pass thresholds of one comparison (see docs/thresholds.md for their calibration).

    A pixel is *bad* when its largest channel error exceeds ``pixel``; a check
    passes when the fraction of bad pixels is at most ``bad_fraction``, the
    mean error at most ``mean`` and the largest error at most ``max``.
    """

    pixel: float = 4.0 / 255.0
    bad_fraction: float = 0.002
    mean: float = 0.5 / 255.0
    max: float = 0.25
    coverage_fraction: float = 0.002  # allowed fraction of pixels whose coverage differs
    # Fewest pixels a check must compare (reference coverage minus don't-care, at the grading
    # resolution).  Below 1 / bad_fraction = 500 pixels a single stray pixel already exceeds the
    # bad fraction, and a scene that shows (almost) nothing passes every shader: that is a lab
    # error, never a pass (docs/thresholds.md).
    min_compared_pixels: float = 500.0


@dataclass(frozen=True)
class ProgramSpec:
    """One shader pair the student writes, and the reference it is graded against."""

    name: str  # e.g. "phong"
    vertex: str  # file name in the submission, e.g. "phong.vert"
    fragment: str
    reference: str  # reference program in reference_shaders/, e.g. "phong"


@dataclass(frozen=True)
class CheckSpec:
    """What every check has, whatever the kind of lab; each kind's grader adds its own fields."""

    id: str
    title: str
    points: float
    hidden: bool = False
    mutants: tuple[str, ...] = ()  # catalogue ids to try when it fails ("*" = all of the lab)
    tolerance: Tolerance = field(default_factory=Tolerance)
    description: str = ""


@dataclass(frozen=True, kw_only=True)
class LightingCheck(CheckSpec):
    """A lighting lab's check: one program rendered over one scene with one term isolated."""

    program: str  # which ProgramSpec
    scene: str  # scene name in scenes/
    term: str = "full"  # which term is isolated
    vary: tuple[str, ...] = ()  # hidden checks: what to vary from the seed ("lights", "material")


@dataclass(frozen=True, kw_only=True)
class ColourCheck(CheckSpec):
    """A colour lab's check: one GLSL function evaluated on its grid of inputs."""

    function: str
    # None when the lab writes no [tolerance] for it: the function's calibrated thresholds
    # (colour/compare.py) apply.  Told apart from a written one by None, not by comparing with
    # Tolerance(): a lab that writes the lighting defaults means them.
    tolerance: Optional[Tolerance] = None


# Seconds of repair search per submission with failing visible checks (grading/repair.py):
# the check command and --watch wait for it; a teacher's batch has time to spare.
# The renderers a lab may ask to be graded on (lab.toml's ``renderer``): the names of
# gl/context.py's RENDERERS, each of which picks an EGL device.  Here, below io/, so that a
# lab's file is checked when it is read.
RENDERER_NAMES = ("software", "native")


CHECK_REPAIR_BUDGET_S = 2.0
BATCH_REPAIR_BUDGET_S = 10.0


@dataclass(frozen=True)
class LabSpec:
    id: str
    title: str
    kind: str  # "lighting", "colour", ...: its LabKind (io/lab_kinds.py) says how it is read and graded
    root: Path
    files: tuple[str, ...]
    programs: tuple[ProgramSpec, ...] = ()
    provides_nmatrix: bool = True
    checks: tuple[CheckSpec, ...] = ()
    mutants: tuple[str, ...] = ()  # catalogue ids relevant to this lab
    description: str = ""
    # Lighting labs: the output alpha (material.diffuse.a) is judged once per submission;
    # with points it is a check of its own ("alpha"), with 0 a finding worth nothing.
    alpha_points: float = 0.0
    interface: Optional[InterfaceProfile] = None  # what the students write to; None: glgrade's own
    interface_ref: Optional[str] = None  # set when --interface overrode the lab's (travels to the worker)
    # [interface] solution: a folder of the lab holding a model solution written to the lab's
    # profile; glgrade validate grades it through the profile (its own references are written to
    # glgrade's names, so they cannot prove a profile's mapping).
    interface_solution: Optional[str] = None
    # [feedback] repairs: how much of a verified repair a student is shown: "line" (where, and
    # what kind of change), "edit" (the change itself) or "off"; a teacher's batch shows edits.
    repairs: str = "line"
    # [feedback] language: the language the lab's students read their reports in (report/i18n.py);
    # None: --lang or the locale decides
    feedback_language: Optional[str] = None
    # ``renderer``: the renderer this lab grades on when neither --renderer nor GLGRADE_RENDERER
    # names one (one of RENDERER_NAMES); None: Mesa's software renderer, glgrade's default
    renderer: Optional[str] = None

    def with_interface(self, profile: InterfaceProfile, ref: str) -> "LabSpec":
        return replace(self, interface=profile, interface_ref=ref)

    @property
    def max_score(self) -> float:
        return sum(c.points for c in self.checks) + self.alpha_points

    def program(self, name: str) -> ProgramSpec:
        for p in self.programs:
            if p.name == name:
                return p
        raise KeyError(name)

    def visible_checks(self) -> tuple[CheckSpec, ...]:
        return tuple(c for c in self.checks if not c.hidden)
