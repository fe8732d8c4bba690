"""Every input set on which the package asks for colour-science's values (expected.py).

The shipped table (reference_shaders/colour/expected-values.npz) holds colour-science's
answers on each of these, so that grading needs no colour-science; scripts/colour_values.py
writes it and tests/colour/test_shipped_values.py recomputes it.  A new call of
``expected.value`` or ``expected.expected`` on other inputs must add them here.
"""
from __future__ import annotations

import numpy as np

from . import expected as exp_mod
from . import grid as grid_mod
from .pictures import picture_inputs


def input_sets() -> list[tuple[str, np.ndarray]]:
    """(function, inputs) for every value the grading, its diagnosis and its pictures read."""
    out = []
    for function in exp_mod.FROM_COLOUR_SCIENCE:
        out.append((function, grid_mod.grid_for(function)))  # compare.expected_on_grid
    # picture_inputs of the xyz functions converts the RGB picture itself: that first.
    out.append(("linear_rgb_to_xyz", grid_mod.picture_rgb()))
    for function in exp_mod.FROM_COLOUR_SCIENCE:
        out.append((function, picture_inputs(function).reshape(-1, 3)))  # pictures.write_check_images
    cube = grid_mod.cube_points()  # the chromaticity diagram's points
    xyz = exp_mod.value("linear_rgb_to_xyz", cube)
    out += [("linear_rgb_to_xyz", cube), ("xyz_to_xyY", xyz), ("xyz_to_xyY", xyz.astype(np.float32))]
    return out


def compute_table() -> dict[str, np.ndarray]:
    """The table as colour-science computes it now (``EXPECTED``, never the shipped file)."""
    table = {}
    for function, inputs in input_sets():
        x = np.ascontiguousarray(inputs)
        computed = np.asarray(exp_mod.EXPECTED[function](x), dtype=np.float64).reshape(-1, len(exp_mod.CHANNELS[function]))
        table[exp_mod.input_key(function, x)] = computed
    table.update({f"diagram:{name}": v for name, v in exp_mod.computed_diagram_points().items()})
    return table
