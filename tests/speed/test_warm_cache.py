"""The scenes' warm state on disk: a session that starts from it grades exactly as one that computes it."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from grader.diagnose.submission import write_reference_submission
from grader.grading import warm_cache
from grader.grading.session import GradingSession
from grader.io import array_cache, cache_files
from grader.io.labs import find_lab
from grader.io.scenes import load_scene_by_name
from grader.model.request import GradingRequest
from grader.model.spots import FADE_UNIFORMS

ROOT = Path(__file__).resolve().parents[2]
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"
LAB = "lighting-terms"
MUTANT = "half-vector-not-normalized"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "scenes"


def _timeless(x):
    """A result dict without what differs between two runs of the same grade (times, cache marks)."""
    if isinstance(x, dict):
        return {k: _timeless(v) for k, v in x.items() if "time" not in k and k not in ("timings", "render_s", "cached")}
    if isinstance(x, list):
        return [_timeless(v) for v in x]
    return x


def _grade_all(session, faulty):
    lab = find_lab(LAB)
    return [_timeless(session.grade(GradingRequest.of(lab, include_hidden=True, seed=5), folder).to_dict())
            for folder in (CORRECT, faulty)]


# The sessions are left open, as they were when a session made after another's close()
# started with GL_INVALID_OPERATION pending; SceneRenderer.release() mends that now
# (tests/grading/test_session_close.py).


def test_a_session_from_the_disk_cache_grades_as_one_that_computes(ctx, cache, tmp_path):
    faulty = write_reference_submission(find_lab(LAB), tmp_path / "faulty", MUTANT)
    fresh = GradingSession(ctx, disk_cache=False, repair_budget=0)
    expected = _grade_all(fresh, faulty)
    assert not cache.exists()

    filling = GradingSession(ctx, repair_budget=0)
    assert _grade_all(filling, faulty) == expected
    entries = len(list(cache.glob(f"*{array_cache.SUFFIX}")))
    assert entries > 10  # probes, masks, reference and mutant renders

    warm = GradingSession(ctx, repair_budget=0)
    assert _grade_all(warm, faulty) == expected
    states = list(warm._scenes.values())
    assert states and all(s.references for s in states)
    assert all(img.timings.get("cached") for s in states for img in (*s.references.values(), *s.mutants.values()))
    # No program of glgrade's own is compiled: the contract a student's interface is checked
    # against and the reference's pace-sample time are on disk too (compiling and JIT-compiling
    # a reference was about 0.15 s, a third of a cold check); no mutant program either.
    assert list(warm._programs) == []
    assert len(list(cache.glob(f"*{array_cache.SUFFIX}"))) == entries  # nothing new written


def test_a_tampered_entry_is_recomputed(ctx, cache, tmp_path):
    faulty = write_reference_submission(find_lab(LAB), tmp_path / "faulty", MUTANT)
    expected = _grade_all(GradingSession(ctx, disk_cache=False, repair_budget=0), faulty)
    _grade_all(GradingSession(ctx), faulty)
    for entry in sorted(cache.glob(f"*{array_cache.SUFFIX}")):  # every entry truncated: none may be used
        entry.write_bytes(entry.read_bytes()[: entry.stat().st_size // 2])
    again = GradingSession(ctx, repair_budget=0)
    assert _grade_all(again, faulty) == expected
    assert not any(img.timings.get("cached") for s in again._scenes.values() for img in s.references.values())


def test_the_key_names_the_renderer_the_mesa_settings_and_the_scene(monkeypatch):
    scene = load_scene_by_name("sphere-directional")
    key = warm_cache.scene_key(scene, "llvmpipe A")
    assert key == warm_cache.scene_key(scene, "llvmpipe A")
    assert key != warm_cache.scene_key(scene, "llvmpipe B")
    assert key != warm_cache.scene_key(scene.with_size(64, 64), "llvmpipe A")
    monkeypatch.setenv("GALLIVM_PERF", "something-else")
    assert key != warm_cache.scene_key(scene, "llvmpipe A")


def test_off_means_nothing_on_disk(ctx, tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", "off")
    session = GradingSession(ctx, repair_budget=0)
    session.grade(GradingRequest.of(find_lab(LAB)), CORRECT)
    assert cache_files.cache_root() is None and not any(tmp_path.iterdir())


def test_the_stored_contract_and_pace_are_the_computed_ones(ctx, cache):
    """What a cold worker reads instead of compiling a reference is what the reference says."""
    from grader.gl.contract import Contract
    from grader.grading.lighting import LightingGrader

    lab = find_lab(LAB)
    reference = lab.programs[0].reference
    # The reference's own uniforms of a course's spot fade are no part of the lab's interface.
    fades = [name for _, name, _ in FADE_UNIFORMS]
    computed = Contract.from_programs([GradingSession(ctx, disk_cache=False, repair_budget=0).reference_program(reference)],
                                      leave_out=fades).entries
    assert ("uniform", "lights[].position") in computed and not {("uniform", f) for f in fades} & set(computed)
    assert LightingGrader(GradingSession(ctx)).contract(lab, reference).entries == computed  # computed, stored
    again = GradingSession(ctx, repair_budget=0)
    assert LightingGrader(again).contract(lab, reference).entries == computed  # read back
    assert list(again._programs) == []

    key = warm_cache.pace_key("scene", reference, "full", again.reference_sources(reference))
    assert warm_cache.load_pace(key) is None
    warm_cache.store_pace(key, 0.00042)
    assert warm_cache.load_pace(key) == 0.00042
    assert warm_cache.load_pace(warm_cache.pace_key("scene", reference, "diffuse",
                                                     again.reference_sources(reference))) is None
    warm_cache.store_pace(key, float("nan"))  # a value no measurement gives is a miss
    assert warm_cache.load_pace(key) is None


def test_a_spot_s_fall_off_and_inner_cone_are_in_the_key(ctx, cache):
    """A hard and a soft spot, or two inner cones, never share a cached reference image."""
    session = GradingSession(ctx, repair_budget=0)
    lighting = session.load_scene("spotlight-plane").lighting
    spot = lighting.lights[0]
    variants = [lighting] + [replace(lighting, lights=(replace(spot, **fade),)) for fade in (
        {"spot_falloff": "hard-edge"},
        {"spot_falloff": "smoothstep", "spot_inner_cutoff": 18.75},
        {"spot_falloff": "smoothstep", "spot_inner_cutoff": 10.0},
        {"spot_falloff": "linear-cosine", "spot_inner_cutoff": 18.75})]
    states = [session.scene_state("spotlight-plane", lighting=v) for v in variants]
    assert len({s.cache_key for s in states}) == len(variants)
    drawn = [session.reference_render(s, "phong", "full") for s in states]
    assert not any(image.timings.get("cached") for image in drawn)  # each drawn, none read from another's
    for i, a in enumerate(drawn):
        for b in drawn[i + 1:]:
            assert np.abs(a.colour - b.colour).max() > 0.01
    again = GradingSession(ctx, repair_budget=0)  # and each is read back as itself
    for v, image in zip(variants, drawn):
        read = again.reference_render(again.scene_state("spotlight-plane", lighting=v), "phong", "full")
        assert read.timings.get("cached") and np.array_equal(read.colour, image.colour)
