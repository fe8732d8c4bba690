"""The one grading request (grader/model/request.py): no function of grader/ takes the grading
options one by one, and the worker's job message carries a request there and back unchanged."""
from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import click
from click.testing import CliRunner

from grader.isolation.sandbox import make_job, request_of_job
from grader.io.labs import find_lab, resolve_request
from grader.model.request import GradingOptions, GradingRequest, WorkerLimits

GRADER = Path(__file__).resolve().parents[1] / "grader"

# A parameter named like one of these is a grading option carried by hand; each group is one
# option (a function may take one of them: a worker's memory limit, a sink's language).
OPTION_NAMES = {
    "hidden": "hidden", "include_hidden": "hidden",
    "seed": "seed",
    "timeout": "timeout",
    "memory": "memory", "memory_mb": "memory",
    "artifacts": "images", "images": "images", "passed_images": "images", "all_images": "images",
    "diagnose": "diagnose", "no_diagnose": "diagnose",
    "interface": "interface",
    "repair_budget": "repair_budget",
    "show_edits": "show_edits",
    "renderer": "renderer",
    "lang": "language", "language": "language",
}
# ``show_hidden`` is not among them: it is what a sink prints of a result (the hidden checks'
# rows or only their count), not how the submission is graded.


def _carried_by_hand():
    for path in sorted(GRADER.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                a = node.args
                names = [p.arg for p in a.posonlyargs + a.args + a.kwonlyargs]
                options = sorted({OPTION_NAMES[n] for n in names if n in OPTION_NAMES})
                if len(options) >= 2:
                    yield f"{path.relative_to(GRADER.parent)}:{node.lineno} {getattr(node, 'name', 'lambda')}: {options}"


def test_no_function_carries_two_grading_options_one_by_one():
    # The request's own constructor is a dataclass's (no def to find), its resolver
    # (io/labs.resolve_request) takes a GradingOptions, the click decorator builds one.
    assert list(_carried_by_hand()) == []


def test_the_walk_finds_a_function_that_would():
    tree = ast.parse("def grade(lab, folder, *, seed=None, include_hidden=False): ...")
    node = tree.body[0]
    names = [p.arg for p in node.args.args + node.args.kwonlyargs]
    assert len({OPTION_NAMES[n] for n in names if n in OPTION_NAMES}) == 2


def test_every_option_of_the_request_is_named_in_the_walk():
    """A field added to the request is a name the walk looks for (or the walk is told why not)."""
    fields = {f.name for f in dataclasses.fields(GradingOptions)} - {"limits"}
    fields |= {f.name for f in dataclasses.fields(WorkerLimits)}
    assert fields <= set(OPTION_NAMES), fields - set(OPTION_NAMES)


def test_a_job_message_carries_the_request_there_and_back(tmp_path):
    lab = find_lab("lighting-terms", "learnopengl")
    request = GradingRequest.of(lab, include_hidden=True, seed=7, artifacts=tmp_path / "art", images=True,
                                diagnose=False, passed_images=False, repair_budget=3.5, show_edits=True,
                                interface="learnopengl")
    message = make_job(request, tmp_path, job="ann")
    assert message["interface"] == "learnopengl" and message["job"] == "ann"
    back = request_of_job(message, lab)
    # The limits and the reports' choices stay with the parent: the worker is given what grading uses.
    assert back == dataclasses.replace(request, artifacts=(tmp_path / "art").resolve())


def test_resolve_loads_the_lab_through_the_profile_asked_for():
    request = resolve_request("lighting-terms", GradingOptions(interface="learnopengl", seed=3))
    assert request.lab.interface_ref == "learnopengl" and request.seed == 3
    assert request.checks == request.lab.visible_checks()
    assert dataclasses.replace(request, include_hidden=True).checks == request.lab.checks


def test_one_decorator_reads_the_options_into_one_request():
    from grader.commands import options
    from grader.commands.options import grading_options

    seen = []

    @click.command()
    @click.argument("lab")
    @grading_options(options.timeout(30.0), options.memory(), options.hidden(True, "hidden too"),
                     options.seed("seed"), options.images(), options.interface(), show_edits=True)
    def command(lab, options) -> None:
        seen.append((lab, options))

    result = CliRunner().invoke(command, ["normals", "--timeout", "5", "--memory", "0", "--no-hidden",
                                          "--seed", "4", "--all-images", "--interface", "webgl"])
    assert result.exit_code == 0, result.output
    assert seen == [("normals", GradingOptions(limits=WorkerLimits(timeout=5.0, memory_mb=0), include_hidden=False,
                                               seed=4, images=True, passed_images=True, interface="webgl",
                                               show_edits=True))]


def test_the_worker_and_the_model_agree_on_the_memory_default():
    # spawn.py keeps its own (the launcher imports it before any of the model)
    from grader.isolation.spawn import DEFAULT_MEMORY_MB

    assert WorkerLimits().memory_mb == DEFAULT_MEMORY_MB
