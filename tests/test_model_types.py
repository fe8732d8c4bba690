"""Every dataclass of grader/model/ has annotations that resolve (``typing.get_type_hints``):
a name used in an annotation but never imported fails here, not in a tool that reads them."""
from __future__ import annotations

import dataclasses
import importlib
import pkgutil
import typing

import pytest

import grader.model


def _model_dataclasses():
    for info in pkgutil.iter_modules(grader.model.__path__):
        module = importlib.import_module(f"grader.model.{info.name}")
        for value in vars(module).values():
            if dataclasses.is_dataclass(value) and isinstance(value, type) and value.__module__ == module.__name__:
                yield value


CLASSES = sorted(_model_dataclasses(), key=lambda c: (c.__module__, c.__qualname__))


def test_the_model_has_dataclasses():
    assert len(CLASSES) > 10 and {c.__name__ for c in CLASSES} >= {"LabSpec", "SubmissionResult", "Finding"}


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: f"{c.__module__.rsplit('.', 1)[-1]}.{c.__qualname__}")
def test_annotations_resolve(cls):
    hints = typing.get_type_hints(cls)
    assert {f.name for f in dataclasses.fields(cls)} <= set(hints)
