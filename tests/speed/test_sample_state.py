"""A timed pace sample draws in the very state of the check's full render (gl/render.py _begin):
its colours are written.  Its depth-only clear masks the colours off for a moment; moderngl
applies a framebuffer's mask to GL only when the framebuffer is used or cleared, so a mask
restored without use() left the sample drawing with colour writes off: a state of its own,
for which llvmpipe compiled each program a second time before the full render."""
from __future__ import annotations

import numpy as np

from grader.grading.pace import choose_sample
from grader.io.labs import find_lab
from grader.model.terms import isolate_term


def _box_pixels(renderer, box) -> np.ndarray:
    x, y, w, h = box
    data = renderer._fbo.read(components=4, dtype="f4", attachment=0)
    image = np.frombuffer(data, np.float32).reshape(renderer.scene.height, renderer.scene.width, 4)
    return image[y:y + h, x:x + w]  # GL rows, bottom up, as the box is given


def test_a_timed_sample_writes_its_colours_as_the_full_render_does(grading):
    lab = find_lab("lighting-terms")
    check = next(c for c in lab.visible_checks() if c.term == "emission")
    state = grading.scene_state(check.scene, check.vary, 5)
    program = grading.reference_program(lab.program(check.program).reference)
    materials = [o.material for o in isolate_term(state.scene, check.term).objects]
    sample = choose_sample(state)
    renderer = state.renderer
    full = renderer.render(program, materials=materials, provide_nmatrix=lab.provides_nmatrix)
    x, y, w, h = sample.box
    expected = full.colour[::-1][y:y + h, x:x + w]  # render() gives rows top down
    assert (expected[..., :3] > 0).any()  # an emissive object is drawn there

    renderer._fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    seconds = renderer.time_sample(program, sample.spans, sample.box, materials,
                                   provide_nmatrix=lab.provides_nmatrix)
    assert seconds >= 0
    drawn = _box_pixels(renderer, sample.box)
    # The sample's triangles are some of the object's: where they cover the box, the very colours.
    covered = drawn[..., 3] > 0
    assert covered.any()
    np.testing.assert_array_equal(drawn[covered], expected[covered])
    # ... and nothing outside the box: the scissor bounds what a sample costs.
    whole = np.frombuffer(renderer._fbo.read(components=4, dtype="f4", attachment=0), np.float32)
    whole = whole.reshape(renderer.scene.height, renderer.scene.width, 4).copy()
    whole[y:y + h, x:x + w] = 0.0
    assert not whole.any()
