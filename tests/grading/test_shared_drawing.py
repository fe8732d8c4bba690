"""Workers grading at once share the mistakes' renders they all need (GradingSession.mutant_renders):
each draws its own share first, and the renders are the same whoever draws them."""
from __future__ import annotations

import numpy as np
import pytest

from grader.grading.session import GradingSession, drawing_order
from grader.io.labs import find_lab
from grader.isolation.spawn import SLOT_ENV, slotted, worker_slot


@pytest.mark.parametrize("count", [1, 2, 3, 5])
def test_every_worker_draws_everything_once_its_own_share_first(count):
    items = [f"m{i}" for i in range(20)]
    orders = [drawing_order(items, k, count) for k in range(count)]
    for k, order in enumerate(orders):
        assert sorted(order) == sorted(items)
        share = items[k::count]
        assert order[:len(share)] == share
    firsts = [set(order[:len(items[k::count])]) for k, order in enumerate(orders)]
    assert set().union(*firsts) == set(items) and sum(map(len, firsts)) == len(items)  # the shares split them


def test_an_early_worker_goes_on_from_the_far_end_of_the_others_shares():
    items = list(range(8))
    assert drawing_order(items, 0, 2) == [0, 2, 4, 6, 7, 5, 3, 1]
    assert drawing_order(items, 1, 2) == [1, 3, 5, 7, 6, 4, 2, 0]


@pytest.mark.parametrize("text, slot", [("1/2", (1, 2)), ("0/1", (0, 1)), ("", (0, 1)), ("2/2", (0, 1)),
                                        ("-1/2", (0, 1)), ("a/b", (0, 1)), ("1/0", (0, 1)), ("3", (0, 1))])
def test_a_workers_slot_is_read_or_it_is_the_only_one(text, slot):
    assert worker_slot({SLOT_ENV: text} if text else {}) == slot


def test_the_executor_tells_each_worker_its_own_slot():
    envs = slotted({"PATH": "/bin"}, 3)
    assert [worker_slot(e) for e in envs] == [(0, 3), (1, 3), (2, 3)]
    assert all(e["PATH"] == "/bin" for e in envs)


def test_a_render_is_the_same_drawn_here_or_loaded_from_another_workers_drawing(ctx):
    """Slot 0 of 2 draws (and stores), slot 1 of 2 then loads from the disk cache, and a session
    without the cache draws every one again: the same floats, keyed in the order asked."""
    lab = find_lab("lighting-terms")
    check = next(c for c in lab.checks if c.hidden)  # a varied scene: a batch's new seed draws it new
    program = lab.program(check.program).reference
    ids = list(lab.mutants)[:6][::-1]
    got = []
    for slot, cache in [((0, 2), True), ((1, 2), True), ((0, 1), False)]:
        session = GradingSession(ctx, disk_cache=cache, worker_slot=slot)
        try:
            state = session.scene_state(check.scene, check.vary, 3)
            got.append({m: r.colour.copy() for m, r in session.mutant_renders(state, ids, program, check.term).items()})
        finally:
            session.close()
    assert [list(g) for g in got] == [ids] * 3
    for m in ids:
        np.testing.assert_array_equal(got[0][m], got[1][m])
        np.testing.assert_array_equal(got[0][m], got[2][m])
