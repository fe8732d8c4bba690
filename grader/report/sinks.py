"""The sinks, registered once: what each writes, where to, and the module that writes it.

A sink reads a result and writes it somewhere; none renders or grades.  Each one
is a ``Sink`` in ``SINKS``, and the commands ask the registry rather than naming
the modules: ``glgrade check`` has one ``--NAME PATH`` option per file sink and
calls every terminal and environment sink, the platform commands look theirs up
by name, the class export writes its gradebook through the class sink.  A new
sink is its module plus one ``register`` (tests/report/test_sinks.py adds one).

A sink's module is imported only when the sink is used (rich, matplotlib and the
like stay unloaded otherwise).  What the module provides depends on the sink's kind:

``terminal``, ``environment``, ``file``
    ``write_result(result, path, *, show_hidden) -> None``; ``path`` is None for the
    terminal, and an environment sink writes only where its environment asks
    (GitHub's annotations when ``GITHUB_ACTIONS`` is set).
``platform``
    ``platform_results(result) -> dict``, ``platform_failed(message, max_score, elapsed_s)
    -> dict`` (the grader's own failure, as the student sees it) and
    ``write_results(d, path)``: a course platform's results file.
``class``
    ``write_class(rows, path, check_ids, *, names) -> Path``: one file for a class.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Optional

KINDS = {
    "terminal": "the report on the terminal, always",
    "environment": "written when the environment asks for it (a CI service's variables)",
    "file": "one submission's result to a file, when its option names one",
    "platform": "a course platform's results file",
    "class": "one file for a whole class",
}


@dataclass(frozen=True)
class Sink:
    name: str  # the registry's key; a file sink's option is --NAME
    kind: str  # one of KINDS
    help: str  # what it writes, as the option's help says it
    module: str  # the module that writes it, imported when the sink is used
    needs_images: bool = False  # it embeds the checks' pictures: grading must write them

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"sink {self.name!r}: unknown kind {self.kind!r}; expected one of {', '.join(KINDS)}")

    def load(self) -> ModuleType:
        return importlib.import_module(self.module)

    def write_result(self, result, path, *, show_hidden: bool) -> None:
        self.load().write_result(result, path, show_hidden=show_hidden)


SINKS: dict[str, Sink] = {}


def register(sink: Sink) -> Sink:
    """Add ``sink``; registering the same one again is harmless, another under a taken name is refused."""
    known = SINKS.get(sink.name)
    if known is not None and known != sink:
        raise ValueError(f"a sink named {sink.name!r} is registered already ({known.module})")
    SINKS[sink.name] = sink
    return sink


def sinks(kind: Optional[str] = None) -> tuple[Sink, ...]:
    """The registered sinks (of ``kind``), in the order they were registered."""
    return tuple(s for s in SINKS.values() if kind is None or s.kind == kind)


def sink(name: str) -> Sink:
    if name not in SINKS:
        raise KeyError(f"no sink {name!r} (known: {', '.join(SINKS)})")
    return SINKS[name]


for _sink in (
    Sink("terminal", "terminal", "the report on the terminal", "grader.report.console"),
    Sink("json", "file", "write the result as JSON", "grader.report.json_report"),
    Sink("html", "file", "write a self-contained HTML report", "grader.report.html", needs_images=True),
    Sink("junit", "file", "write JUnit XML for CI", "grader.report.junit"),
    Sink("github", "environment", "GitHub Actions annotations and job summary", "grader.report.github"),
    Sink("csv", "class", "a gradebook CSV for many submissions", "grader.report.csv_report"),
    Sink("gradescope", "platform", "Gradescope's results.json", "grader.report.gradescope"),
    Sink("prairielearn", "platform", "PrairieLearn's external-grader results.json", "grader.report.prairielearn",
         needs_images=True),
):
    register(_sink)
del _sink
