"""Each object's front faces are drawn first (gl/render.py front_faces_first): the pictures are the
ones drawn in the mesh's own order, bit for bit, and the back faces cost less."""
from __future__ import annotations

import numpy as np
import pytest

from grader.gl.render import SceneRenderer, front_faces_first
from grader.io.labs import find_lab
from grader.io.meshes import build_mesh
from grader.io.scenes import load_scene_by_name
from grader.model import matrices
from grader.model.terms import isolate_term


def _front(soup, mvp):
    clip = np.c_[np.asarray(soup.positions, np.float64), np.ones(len(soup.positions))] @ mvp.T
    ndc = (clip[:, :2] / clip[:, 3:]).reshape(-1, 3, 2)
    a, b, c = ndc[:, 0], ndc[:, 1], ndc[:, 2]
    return ((b - a)[:, 0] * (c - a)[:, 1] - (c - a)[:, 0] * (b - a)[:, 1]) > 0


def test_front_faces_come_first_each_group_in_the_meshs_order():
    scene = load_scene_by_name("sphere-directional")
    obj = scene.objects[0]
    soup = build_mesh(obj)
    mvp = (matrices.projection_matrix(scene.camera, scene.aspect) @ matrices.view_matrix(scene.camera)
           @ matrices.model_matrix(obj.transform))
    drawn = front_faces_first(soup, mvp)
    front = _front(soup, mvp)
    assert 0 < front.sum() < len(front)  # a sphere shows about half its faces
    tri = np.asarray(soup.positions).reshape(-1, 9)
    expected = np.concatenate([tri[front], tri[~front]]).reshape(-1, 3)
    np.testing.assert_array_equal(drawn.positions, expected)
    np.testing.assert_array_equal(np.asarray(drawn.normals).reshape(-1, 9),
                                  np.concatenate([np.asarray(soup.normals).reshape(-1, 9)[m] for m in (front, ~front)]))
    assert not drawn.positions.flags.writeable


def _in_mesh_order(renderer: SceneRenderer) -> SceneRenderer:
    """The same renderer drawing every object in its mesh's own order."""
    plain = SceneRenderer.__new__(SceneRenderer)
    plain.__dict__.update(renderer.__dict__)
    plain.meshes = [build_mesh(obj) for obj in renderer.scene.objects]
    plain._buffers = [{"position": renderer.ctx.buffer(np.ascontiguousarray(m.positions, "f4").tobytes()),
                       "normal": renderer.ctx.buffer(np.ascontiguousarray(m.normals, "f4").tobytes())}
                      for m in plain.meshes]
    plain._vaos, plain._token = {}, object()
    return plain


@pytest.mark.parametrize("lab_name", ["lighting-terms", "light-sources", "shading-modes", "normals"])
def test_every_checks_reference_is_the_same_bit_for_bit_drawn_in_the_meshs_order(grading, lab_name):
    lab = find_lab(lab_name)
    for check in lab.checks:
        spec = lab.program(check.program)
        state = grading.scene_state(check.scene, check.vary, 5)
        program = grading.reference_program(spec.reference)
        materials = [o.material for o in isolate_term(state.scene, check.term).objects]
        ours = state.renderer.render(program, materials=materials, provide_nmatrix=lab.provides_nmatrix)
        plain = _in_mesh_order(state.renderer)
        try:
            theirs = plain.render(program, materials=materials, provide_nmatrix=lab.provides_nmatrix)
        finally:
            for vao in plain._vaos.values():
                vao.release()
            for buffers in plain._buffers:
                for buffer in buffers.values():
                    buffer.release()
        np.testing.assert_array_equal(ours.colour, theirs.colour, err_msg=f"{lab_name}/{check.id}")
        np.testing.assert_array_equal(ours.depth, theirs.depth, err_msg=f"{lab_name}/{check.id}")
