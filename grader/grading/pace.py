"""Is a student's program far slower than the reference?  Measured at a bounded cost.

llvmpipe ends every loop after 65535 iterations, so an endless loop in a
shader finishes, with plausible colours, after seconds to many minutes:
whether it then passes or times out depends on the machine's load.  Before
the student's full draw of a scene, the student's program draws a small
sample of it (64 triangles of the most visible object: their vertices, and
their fragments inside an 8x8 pixel scissor box) that the reference has drawn
in the same worker, and the
two times are compared as a ratio of CPU times, which the machine's load
does not change (so the reference's is measured once per scene and term, and
kept in the disk cache for the next worker: warm_cache.pace_key);
a runaway shader costs one sample draw (about 1/100 of the fragments of a
128-pixel render and 1/80 of a 5120-triangle sphere's vertices, so that a
vertex-stage loop weighs in the sample about as much as in the full draw;
with 4 triangles it weighed 13 times less, and a vertex ``for (;;)`` drew
its sample at 3 to 4 times the floor, never flagged, while each of its
128-pixel draws took a second), not the full draw.

Times are CPU time of the worker (llvmpipe's threads included), not wall
time, so other processes on the machine do not enter the ratio; and only of
the draw call and the wait for it (ctx.finish), with the state the draw
reads set before the clock starts (SceneRenderer.time_sample), so every
interface is timed alike: a uniform-reading program and one that reads
OpenGL's built-in state under gl-compat (some hundred Python-side GL calls
per object, gl/compat.py: with them a correct shader's sample took 2 to 5
times the reference's) pay for their draws only.  The first draw of a
program includes compiling its machine code (up to about 500 times the floor for
a correct shader with the worker's ``GALLIVM_PERF=nopt``), so a first
sample over the limit is drawn once more and only the warm one decides; and
before a ``too-slow`` verdict the reference is drawn in this very process, just
then, when its time came from the disk cache: the slower of its two times is
the yardstick, and the student's sample is drawn a third time against it (on
a fully loaded machine a correct shader's two warm samples once came out at
ten times a reference time stored by another worker).
Measured on llvmpipe (docs/threat-model.md; benchmarks/calibrate_pace.py),
in glgrade's interface and under gl-compat: the reference's sample draw
takes 0.02 to 0.16 ms (0.02 to 0.05 in five runs of seven), and its
slowest of five repeats up to 6 times its fastest, so it counts as no less
than ``FLOOR_S`` (0.2 ms), which keeps the yardstick from being a draw too
short to time steadily (the ratio against the floor is a lower bound, and
said so).  Correct
shaders, also written the long way round (every light slot lit, two
``inverse()`` or three hand-made inverses per fragment, lighting computed
four times, 64 sines per fragment), drew the warm sample at 0.1 to 2.0
times that; runaway loops from about 17 (a vertex-stage ``for (;;)`` with a
light body, which llvmpipe stops after 65535 iterations; 17 to 91 over the
checks) to 1,000 and more (the endless loops of the tests, up to 16,000;
docs/threat-model.md has each calibration).  ``RATIO_LIMIT`` is 10, five
times the slowest correct shader; a loop it lets through is light enough
for its full draw to take well under the grading time limit.  When a
sample is too slow it is drawn with an empty scissor box as well, which
runs the vertex stage alone, to name the stage: twice, the quicker deciding, as for every
verdict here, since one draw of a fraction of a millisecond can take in the machine's own
work (the kernel reclaiming memory for the process, under load), and a fragment shader's
loop would then be named the vertex shader's.

The sample above is the same for every submission, and glgrade's source says where it is:
a loop written to run everywhere but there (``gl_FragCoord`` outside the box, or
``gl_VertexID`` outside the span) drew the sample at full speed and ended at the wall-clock
limit, its verdict and marks depending on ``--timeout``.  So a sample that passes is
followed by a scattered one that a student cannot predict: SCATTER_BOXES boxes of
SCATTER_BOX_PX pixels centred on covered pixels drawn at random over the whole picture
(every object, in proportion to its area), each drawn with the triangles around the one
at its pixel (so the vertex span is as unpredictable), as many fragments and vertices in
all as the fixed sample, their CPU times summed.  The yardstick stays the reference's fixed sample: the reference
costs about the same per covered fragment and per vertex everywhere, and a slow path
that a box meets costs hundreds of times more.  The positions come from the operating
system's randomness (``GLGRADE_PACE_SEED``, the grader's own setting, fixes them for
tests); a loop confined to a fraction f of the covered pixels escapes one check's boxes
with probability about (1 - f) ** SCATTER_BOXES, and every check draws new ones.
"""
from __future__ import annotations

import os
import random
from dataclasses import dataclass, replace
from typing import Callable, Optional

import numpy as np

from . import warm_cache
from .scene_state import SceneState

SAMPLE_BOX_PX = 8
SAMPLE_TRIANGLES = 64  # vertices weigh in the sample as in a full draw (docstring)
RATIO_LIMIT = 10.0
FLOOR_S = 0.0002  # seconds; the reference's sample draw mostly takes a tenth to a quarter of it (see above)
SCATTER_BOXES = 4
SCATTER_BOX_PX = 4  # 4 boxes of 4x4: the fixed box's 64 fragments (docstring)
SEED_ENV = "GLGRADE_PACE_SEED"


def _rng() -> random.Random:
    seed = os.environ.get(SEED_ENV)
    return random.Random(seed) if seed else random.SystemRandom()


@dataclass(frozen=True)
class Sample:
    spans: tuple[tuple[int, int], ...]  # per object (first vertex, vertex count)
    box: tuple[int, int, int, int]  # x, y, w, h in GL window coordinates (origin bottom left)


@dataclass(frozen=True)
class Pace:
    student_s: float
    reference_s: float
    stage: Optional[str] = None  # "vertex" or "fragment" when too slow

    @property
    def ratio(self) -> float:
        return self.student_s / max(self.reference_s, FLOOR_S)

    @property
    def too_slow(self) -> bool:
        return self.ratio > RATIO_LIMIT


def choose_sample(state: SceneState) -> Optional[Sample]:
    """A few triangles and pixels that the reference covers: around the centre of the most
    covered triangle of the most covered object.  None when nothing is drawn."""
    probe = state.probe
    covered = probe.coverage
    if not covered.any():
        return None
    ids, counts = np.unique(probe.object_id[covered], return_counts=True)
    obj = int(ids[np.argmax(counts)])
    on_obj = probe.object_id == obj
    prims, pixels = np.unique(probe.primitive_id[on_obj], return_counts=True)
    prim = int(prims[np.argmax(pixels)])
    rows, cols = np.nonzero(on_obj & (probe.primitive_id == prim))
    h, w = covered.shape
    size = min(SAMPLE_BOX_PX, w, h)
    x = int(np.clip(int(np.median(cols)) - size // 2, 0, w - size))
    y = int(np.clip(h - 1 - int(np.median(rows)) - size // 2, 0, h - size))  # rows run top down, GL bottom up
    n_triangles = len(state.renderer.meshes[obj].positions) // 3
    first = int(np.clip(prim - SAMPLE_TRIANGLES // 2, 0, max(n_triangles - SAMPLE_TRIANGLES, 0)))
    count = min(SAMPLE_TRIANGLES, n_triangles)
    spans = tuple((3 * first, 3 * count) if i == obj else (0, 0) for i in range(len(state.renderer.meshes)))
    return Sample(spans, (x, y, size, size))


def scattered_samples(state: SceneState, rng: random.Random) -> tuple[Sample, ...]:
    """SCATTER_BOXES small samples at covered pixels drawn at random over the whole picture, each
    with the triangles around the one drawn at its pixel (SAMPLE_TRIANGLES in all: a box's
    fragments are those of the triangles drawn with it); () when nothing is drawn."""
    probe = state.probe
    rows, cols = np.nonzero(probe.coverage)
    if not len(rows):
        return ()
    h, w = probe.coverage.shape
    size = min(SCATTER_BOX_PX, w, h)
    samples = []
    for _ in range(SCATTER_BOXES):
        k = rng.randrange(len(rows))
        r, c = int(rows[k]), int(cols[k])
        obj, prim = int(probe.object_id[r, c]), int(probe.primitive_id[r, c])
        n_triangles = len(state.renderer.meshes[obj].positions) // 3
        count = max(1, min(SAMPLE_TRIANGLES // SCATTER_BOXES, n_triangles))
        first = int(np.clip(prim - count // 2, 0, max(n_triangles - count, 0)))
        x = int(np.clip(c - size // 2, 0, w - size))
        y = int(np.clip(h - 1 - r - size // 2, 0, h - size))  # rows run top down, GL bottom up
        spans = tuple((3 * first, 3 * count) if i == obj else (0, 0) for i in range(len(state.renderer.meshes)))
        samples.append(Sample(spans, (x, y, size, size)))
    return tuple(samples)


class PaceMeter:
    """Measures the student's sample against the reference's, remembering per scene what
    does not change between submissions: the sample, and the reference's CPU time for it
    (CPU time does not depend on the machine's load, so it need not be measured again
    beside each student's).  One per grader, like the GradingSession's other warm state."""

    def __init__(self) -> None:
        self._samples: dict[tuple, Optional[Sample]] = {}
        self._reference_s: dict[tuple, float] = {}
        self._measured_here: set[tuple] = set()  # reference times drawn in this process, not read from disk

    def measure(self, state: SceneState, student, reference: Callable[[], object], reference_key, materials,
                provide_nmatrix: bool, profile=None,
                disk_key: Callable[[], Optional[str]] = lambda: None) -> Optional[Pace]:
        """The student's and the reference's time for the same sample; ``reference`` makes (or
        returns the session's) reference program, called only when its time is not known yet;
        ``reference_key`` names the reference program and the materials (the term) it is drawn
        with; ``profile`` the interface the student's program reads (the reference reads
        glgrade's own); ``disk_key`` makes the key (warm_cache.pace_key) that keeps the reference's
        time for the next process, which then need not compile the reference at all (made only
        when this meter does not know the time yet: every check of a warm worker asks)."""
        if state.key not in self._samples:
            self._samples[state.key] = choose_sample(state)
        sample = self._samples[state.key]
        if sample is None:
            return None
        renderer = state.renderer

        def timed(program, box=sample.box, nmatrix=True, profile=None, spans=sample.spans) -> float:
            return renderer.time_sample(program, spans, box, materials, provide_nmatrix=nmatrix,
                                        profile=profile)

        key = (state.key, reference_key)
        if key not in self._reference_s:
            pkey = disk_key()
            stored = warm_cache.load_pace(pkey)
            if stored is None:
                # The first draw of a fresh program includes llvmpipe's JIT: the warmer of two decides.
                program = reference()
                stored = min(timed(program), timed(program))
                warm_cache.store_pace(pkey, stored)
                self._measured_here.add(key)
            self._reference_s[key] = stored
        ref = self._reference_s[key]

        def on(parts, empty=False) -> float:  # the student's CPU time over samples (empty boxes: vertices only)
            return sum(timed(student, (p.box[0], p.box[1], 0, 0) if empty else p.box, provide_nmatrix, profile,
                             p.spans) for p in parts)

        fixed = (sample,)
        pace = Pace(on(fixed), ref)
        if pace.too_slow:  # a first draw may have compiled it: the warmer of two decides
            pace = Pace(min(pace.student_s, on(fixed)), ref)
        parts = fixed
        if not pace.too_slow:  # the place every submission is sampled: then where none can know
            scattered = scattered_samples(state, _rng())
            if scattered:
                again = Pace(on(scattered), ref)  # warm: the fixed sample's draws compiled the program
                if again.too_slow:
                    # Several small boxes cost more draws than one (each its vertices, its setup):
                    # the yardstick is the reference drawn on the very same boxes, the warmer of two.
                    program = reference()
                    same = min(sum(timed(program, p.box, True, None, p.spans) for p in scattered)
                               for _ in range(2))
                    again = Pace(min(again.student_s, on(scattered)), same)
                    if again.too_slow:
                        pace, parts, ref = again, scattered, same
        if pace.too_slow and parts is fixed and key not in self._measured_here:
            # Before a verdict the student is to read, the yardstick is measured here and now,
            # beside the student's draws: the stored time is another process's, at another moment
            # (a loaded machine once made a correct shader's warm samples ten times the stored
            # reference's).  The slower of the two counts, and the student draws once more.
            program = reference()
            timed(program)  # its first draw in this process may compile it
            now = min(timed(program) for _ in range(3))
            self._reference_s[key] = ref = max(ref, now)
            self._measured_here.add(key)
            pace = Pace(min(pace.student_s, on(parts)), ref)
        if not pace.too_slow:
            return pace
        # Empty boxes: the vertex stage alone; the quicker of two decides, as for every verdict here.
        vertex_only = Pace(min(on(parts, empty=True), on(parts, empty=True)), ref)
        return replace(pace, stage="vertex" if vertex_only.too_slow else "fragment")


class TooSlow(Exception):
    """A student draw far slower than the reference's: grading stops at once."""

    def __init__(self, check_id: str, scene: str, program: str, pace: Pace):
        self.check_id, self.scene, self.program, self.pace = check_id, scene, program, pace
        super().__init__(self.message)

    @property
    def message(self) -> str:
        stage = f"the {self.pace.stage} shader of " if self.pace.stage else ""
        # Against the floor the ratio is a lower bound: the reference drew faster still.
        bound = "at least " if self.pace.reference_s < FLOOR_S else ""
        return (f"{stage}{self.program} drew a sample of check {self.check_id} (scene {self.scene}) "
                f"{bound}{self.pace.ratio:.0f} times slower than the reference (the limit is {RATIO_LIMIT:g}x): "
                f"an endless or very long loop? Grading stopped there")
