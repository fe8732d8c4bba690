"""Fixtures shared by the whole suite.

moderngl calls GL on whatever context is current, so the suite makes ONE
standalone EGL context and every test that draws uses it (a second context
would silently become current and break the first).
"""
from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    """The suite's own disk cache (io/array_cache.py), shared by its child processes: tests
    neither read what an earlier checkout left in ~/.cache/glgrade nor fill it."""
    if "GLGRADE_CACHE_DIR" not in os.environ:
        os.environ["GLGRADE_CACHE_DIR"] = str(tmp_path_factory.mktemp("glgrade-cache"))
    if "GLGRADE_STATE_DIR" not in os.environ:  # the install's secret, which signs the cache's entries
        os.environ["GLGRADE_STATE_DIR"] = str(tmp_path_factory.mktemp("glgrade-state"))
    yield


@pytest.fixture(scope="session")
def ctx():
    from grader.gl.context import create_context

    context = create_context()
    yield context


@pytest.fixture(autouse=True)
def _no_gl_error_left(request):
    """A test that draws must leave no pending GL error behind."""
    yield
    if "ctx" in request.fixturenames:
        error = request.getfixturevalue("ctx").error
        assert error == "GL_NO_ERROR", f"pending OpenGL error after the test: {error}"


@pytest.fixture(scope="session")
def grading(ctx):
    """One warm GradingSession (references, mutants and scene renders cached).

    Its repair search is off unless a test asks for it (``repair_budget=``): the tests of the
    evidence (catalogue, probing, fitting) see what it names before any edit verifies it, and
    tests/grading/test_repair*.py give the search a budget of their own."""
    from grader.grading.session import GradingSession

    session = GradingSession(ctx, repair_budget=0)
    yield session


# -- the oracle tests' figures under xdist (tests/oracle_figures.py) ---------------------------
def _xdist_controller(config) -> bool:
    return not hasattr(config, "workerinput") and bool(getattr(config.option, "numprocesses", None))


def pytest_sessionstart(session):
    if _xdist_controller(session.config):
        import oracle_figures

        oracle_figures.clear_shares(oracle_figures.figures_folder(session.config))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if _xdist_controller(config):
        import oracle_figures

        folder = oracle_figures.figures_folder(config)
        rows = oracle_figures.merge_shares(folder)
        if rows and config.option.verbose > 0:
            oracle_figures.print_tables(terminalreporter, rows, folder)
