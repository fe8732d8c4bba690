"""A third kind of lab is its own files plus one registration (grader/io/lab_kinds.py).

The toy kind below grades something trivial: ``answer.txt`` holds one ``<check id> <value>``
line per check, and a check passes when its value is the lab's ``answer``.  Its check type,
check reader, grader and reference submission are this module's; it touches no file of
glgrade, and the loader, the session and ``glgrade validate``'s proof of a lab take it as
they take lighting and colour labs.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import pytest

from grader.grading.lab_grader import LabOutcome
from grader.io import lab_kinds
from grader.io.lab_kinds import LabKind, register
from grader.io.labs import LabProblems, load_lab
from grader.model.errors import LabError
from grader.model.lab import CheckSpec
from grader.model.result import CheckResult
from grader.model.request import GradingRequest

# -- the toy kind: everything it owns ----------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class ToyCheck(CheckSpec):
    answer: str


def read_toy_check(t, common: dict) -> ToyCheck:
    answer = t.get("answer", str)
    if not answer.strip() or len(answer.split()) != 1:
        raise t.error("answer", "must be one word")
    return ToyCheck(**common, answer=answer)


class ToyGrader:
    check_type = ToyCheck

    def __init__(self, session):
        self.session = session

    def grade(self, request, folder: Path, checks, *, on_check):
        given = dict(line.split(maxsplit=1) for line in (Path(folder) / "answer.txt").read_text().splitlines()
                     if len(line.split()) == 2)
        results = []
        for c in checks:
            got = given.get(c.id, "").strip()
            ok = got == c.answer
            results.append(CheckResult.of(c, passed=ok, message="" if ok else f"{c.id}: {got or 'nothing'} is not it"))
            if on_check:
                on_check(results[-1])
        return LabOutcome(tuple(results))


def write_toy_reference(lab, folder: Path, mutant: Optional[str] = None) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "answer.txt").write_text("".join(f"{c.id} {c.answer}\n" for c in lab.checks))
    return folder


TOY = LabKind("toy", frozenset({"answer"}), read_toy_check, grader=f"{__name__}:ToyGrader",
              reference_submission=f"{__name__}:write_toy_reference")

LAB_TOML = """\
id = "arithmetic"
kind = "toy"
files = ["answer.txt"]

[[checks]]
id = "sum"
points = 1
answer = "4"

[[checks]]
id = "product"
points = 2
answer = "6"
hidden = true
"""


@pytest.fixture
def toy_kind():
    register(TOY)  # the one registration
    yield TOY
    del lab_kinds.KINDS["toy"]


@pytest.fixture
def toy_lab(toy_kind, tmp_path):
    folder = tmp_path / "labs" / "arithmetic"
    folder.mkdir(parents=True)
    (folder / "lab.toml").write_text(LAB_TOML)
    # what a lab hands out (validate asks for both)
    (folder / "README.md").write_text("Write the sum and the product of 2 and 3 in answer.txt.\n")
    (folder / "starter").mkdir()
    (folder / "starter" / "answer.txt").write_text("sum ?\nproduct ?\n")
    return load_lab(folder)


# -- the registry's users take it --------------------------------------------------------


def test_the_loader_reads_a_toy_lab_with_its_kinds_checks(toy_lab):
    assert toy_lab.kind == "toy" and [type(c) for c in toy_lab.checks] == [ToyCheck, ToyCheck]
    assert [c.answer for c in toy_lab.checks] == ["4", "6"] and toy_lab.max_score == 3


def test_the_loader_holds_the_toy_lab_to_its_kinds_schema(toy_kind, tmp_path):
    folder = tmp_path / "labs" / "arithmetic"
    folder.mkdir(parents=True)
    for text, said in [(LAB_TOML.replace('answer = "4"', 'scene = "sphere-point"'), "unknown key"),
                       (LAB_TOML.replace('answer = "4"', 'answer = "two words"'), "must be one word"),
                       (LAB_TOML.replace('kind = "toy"', 'kind = "toys"'), "'lighting', 'colour' or 'toy'"),
                       (LAB_TOML + '[interface]\nprofile = "learnopengl"\n', "only lighting labs")]:
        (folder / "lab.toml").write_text(text)
        with pytest.raises(LabError, match=said):
            load_lab(folder)
    # A kind without a catalogue is given none (not another kind's): any mistake it lists is a problem.
    (folder / "lab.toml").write_text(LAB_TOML.replace('files = ["answer.txt"]',
                                                      'files = ["answer.txt"]\nmutants = ["diffuse-missing"]'))
    with pytest.raises(LabProblems, match="a toy lab has no catalogue of mistakes"):
        load_lab(folder)


def test_the_session_grades_a_toy_lab_with_the_toy_grader(grading, toy_lab, tmp_path):
    right = write_toy_reference(toy_lab, tmp_path / "right")
    result = grading.grade(GradingRequest.of(toy_lab, include_hidden=True), right)
    assert result.passed and result.score == 3 and result.lab == "arithmetic"
    wrong = tmp_path / "wrong"
    wrong.mkdir()
    (wrong / "answer.txt").write_text("sum 5\nproduct 6\n")
    result = grading.grade(GradingRequest.of(toy_lab), wrong)  # the hidden check is not graded: 1 point at stake
    assert not result.passed and result.max_score == 1 and result.checks[0].message == "sum: 5 is not it"


def test_validate_proves_a_toy_lab_with_the_kinds_reference(grading, toy_lab, tmp_path):
    from grader.commands.course import validate_lab

    report = validate_lab(toy_lab, grading, tmp_path / "work")
    assert report.problems == () and report.checks == 2


def test_validate_writes_the_reference_the_kind_names(grading, toy_lab, tmp_path, monkeypatch):
    import sys

    def off_by_one(lab, folder, mutant=None):
        folder = Path(folder)
        folder.mkdir(parents=True)
        (folder / "answer.txt").write_text("sum 5\nproduct 6\n")
        return folder

    from grader.commands.course import validate_lab

    monkeypatch.setattr(sys.modules[__name__], "write_toy_reference", off_by_one)
    (problem,) = validate_lab(toy_lab, grading, tmp_path / "work").problems
    assert problem.key == "checks[0]" and "the reference fails its own check 'sum'" in problem.why


def test_init_writes_the_example_lab_its_kind_registers(toy_kind, tmp_path, monkeypatch):
    from dataclasses import replace

    from grader.commands.course import init_course
    from grader.model.errors import GraderError

    with pytest.raises(GraderError, match="of kind 'lighting' or 'colour'"):  # the toy kind has no example
        init_course(tmp_path / "none", lab="arithmetic", kind="toy")
    register_example = replace(TOY, example=f"{__name__}:toy_example")
    monkeypatch.setitem(lab_kinds.KINDS, "toy", register_example)
    init_course(tmp_path / "course", lab="arithmetic", kind="toy")
    lab = load_lab(tmp_path / "course" / "labs" / "arithmetic")
    assert lab.kind == "toy" and [c.answer for c in lab.checks] == ["4", "6"]
    assert (tmp_path / "course" / "labs" / "arithmetic" / "starter" / "answer.txt").is_file()


def toy_example(lab: str) -> dict:
    return {f"labs/{lab}/lab.toml": LAB_TOML.replace('"arithmetic"', f'"{lab}"'),
            f"labs/{lab}/README.md": "Write the sum and the product of 2 and 3 in answer.txt.\n",
            f"labs/{lab}/starter/answer.txt": "sum ?\nproduct ?\n"}
