"""What the too-slow verdict says of a measured pace (grading/pace.py); the measuring itself is
tried end to end through workers (tests/grading/test_untrusted.py, tests/interfaces/test_three_ways.py)."""
from grader.grading.pace import FLOOR_S, RATIO_LIMIT, Pace, TooSlow


def test_a_reference_faster_than_the_floor_counts_as_the_floor_and_the_ratio_is_a_lower_bound():
    pace = Pace(student_s=0.5, reference_s=FLOOR_S / 10, stage="fragment")
    assert pace.ratio == 0.5 / FLOOR_S and pace.too_slow
    message = TooSlow("ambient", "sphere-directional", "phong", pace).message
    assert message.startswith("the fragment shader of phong drew a sample of check ambient (scene sphere-directional) ")
    assert f"at least {0.5 / FLOOR_S:.0f} times slower than the reference (the limit is {RATIO_LIMIT:g}x)" in message


def test_a_reference_slower_than_the_floor_gives_the_ratio_itself():
    pace = Pace(student_s=0.5, reference_s=0.002)
    message = TooSlow("full", "sphere-point", "phong", pace).message
    assert message.startswith("phong drew a sample") and " 250 times slower than the reference" in message
    assert "at least" not in message


def test_the_limit_is_a_ratio_above_ten():
    assert not Pace(RATIO_LIMIT * 0.001, 0.001).too_slow
    assert Pace(RATIO_LIMIT * 0.001 * 1.01, 0.001).too_slow
