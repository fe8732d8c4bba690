"""Lab, scene and catalogue data are consistent (pure: no GL)."""
from __future__ import annotations

import pytest

from grader.diagnose.catalogue import load_catalogue
from grader.io.labs import list_labs
from grader.io.scenes import load_scene_by_name
from grader.io.shaders import apply_patches, reference_texts
from grader.model.terms import isolate_term

LABS = {lab.id: lab for lab in list_labs()}
LIGHTING = [lab for lab in LABS.values() if lab.kind == "lighting"]
CATALOGUE = load_catalogue()
REQUIRED_MUTANTS = {
    "normal-matrix-not-inverse-transpose", "normal-matrix-cofactor-sign", "normal-not-normalized-vertex",
    "normal-not-renormalized-fragment", "diffuse-not-clamped", "light-vector-not-normalized",
    "light-direction-flipped", "specular-phong-reflect", "specular-no-facing-test",
    "half-vector-not-normalized", "viewer-mode-wrong", "shininess-ignored", "ambient-missing-global",
    "ambient-missing-light", "emission-missing", "emission-attenuated", "attenuation-missing",
    "attenuation-on-directional", "spot-cutoff-degrees-as-cosine", "spot-exponent-ignored",
    "shading-per-vertex", "shading-per-fragment", "shading-not-flat",
}


@pytest.mark.parametrize("lab", LABS.values(), ids=lambda lab: lab.id)
def test_every_lab_has_a_grader_that_owns_its_checks(lab):
    from grader.io.lab_kinds import KINDS

    grader = KINDS[lab.kind].load("grader")
    assert lab.checks and all(type(c) is grader.check_type for c in lab.checks)


def test_the_four_lighting_labs_exist():
    assert {"lighting-terms", "shading-modes", "light-sources", "normals"} <= set(LABS)
    assert LABS["normals"].provides_nmatrix is False
    assert LABS["shading-modes"].files == ("flat.vert", "flat.frag", "gouraud.vert", "gouraud.frag",
                                           "phong.vert", "phong.frag")


def test_catalogue_has_every_required_mistake():
    assert REQUIRED_MUTANTS <= set(CATALOGUE)


@pytest.mark.parametrize("mutant", sorted(CATALOGUE), ids=str)
def test_every_patch_applies_exactly(mutant):
    m = CATALOGUE[mutant]
    if m.use:
        assert m.use in {"phong", "gouraud", "flat"}
        return
    texts = reference_texts()
    patched = apply_patches(texts, m.patches)  # raises when a find string is not there exactly `count` times
    assert patched != texts
    for program in m.programs:
        vs, fs = m.sources(program)
        assert "#include" not in vs.text + fs.text


@pytest.mark.parametrize("lab", LIGHTING, ids=lambda lab: lab.id)
def test_lab_mutants_and_scenes_exist(lab):
    for mid in lab.mutants:
        assert mid in CATALOGUE, f"{lab.id} lists unknown mutant {mid}"
        assert any(CATALOGUE[mid].applies_to(p.reference) for p in lab.programs), mid
    for check in lab.checks:
        load_scene_by_name(check.scene)


@pytest.mark.parametrize("lab", LIGHTING, ids=lambda lab: lab.id)
def test_every_term_check_has_its_term_in_the_scene(lab):
    """A term check on a scene without that term would compare black with black."""
    for check in lab.checks:
        scene = isolate_term(load_scene_by_name(check.scene), check.term)
        if check.term == "emission":
            assert any(max(o.material.emission[:3]) > 0 for o in scene.objects), check.id
        elif check.term in ("diffuse", "specular"):
            attr = check.term
            assert any(max(getattr(o.material, attr)[:3]) > 0 for o in scene.objects), check.id
            assert any(max(getattr(light, attr)[:3]) > 0 for light in scene.lighting.lights), check.id


def test_starters_exist_for_every_lab():
    for lab in LABS.values():
        for name in lab.files:
            assert (lab.root / "starter" / name).is_file(), f"{lab.id}: starter/{name} missing"
        assert (lab.root / "README.md").is_file(), f"{lab.id}: README.md missing"
