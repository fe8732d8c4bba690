"""A result's values in their canonical form: Python numbers, one NaN for "not measured",
infinities as floats, read-only mappings.

Below both the findings and the results (model/findings.py, model/result.py), which hold
such values, so that neither has to import the other for them.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, Optional

# Every NaN in a result is this one object.  Python compares containers by
# identity before equality, so two results holding "not measured" compare
# equal, which a fresh float("nan") never would.
NOT_MEASURED = math.nan

_INFINITIES = {"inf": math.inf, "-inf": -math.inf}


def plain(value: Any) -> Any:
    """``value`` as the model keeps it: Python scalars (NumPy's converted), lists
    for sequences, every NaN (or None) as NOT_MEASURED, ``"inf"``/``"-inf"`` as floats.

    This is the canonical form the JSON codec maps one to one onto strict JSON.
    """
    # The exact built-in types first: most values of a result are, and the chain below would
    # give each of them the same answer after up to seven tests (a batch of 32 made 60 000
    # calls, 0.36 s of CPU).  A subclass (bool of int, a str enum) still takes the chain.
    kind = type(value)
    if kind is float:
        return NOT_MEASURED if value != value else value
    if kind is int:
        return value
    if kind is str:
        return _INFINITIES.get(value, value)
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if value is None:
        return NOT_MEASURED
    if isinstance(value, str):
        return _INFINITIES.get(value, value)
    if isinstance(value, bool):
        return value
    if hasattr(value, "tolist") and not isinstance(value, (int, float)):  # NumPy scalar or array
        return plain(value.tolist())
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return NOT_MEASURED if math.isnan(value) else float(value)
    raise TypeError(f"a result cannot hold {type(value).__name__} {value!r}")


def real(value: Any) -> float:
    """A measurement: a float, NaN (None, "not measured") as NOT_MEASURED, "inf"/"-inf" as infinities."""
    if value is None:
        return NOT_MEASURED
    if isinstance(value, str) and value not in _INFINITIES:
        raise ValueError(f"not a measurement: {value!r}")
    value = float(value)
    return NOT_MEASURED if math.isnan(value) else value


def frozen_map(d: Optional[Mapping], convert=plain) -> Mapping:
    return MappingProxyType({str(k): convert(v) for k, v in (d or {}).items()})
