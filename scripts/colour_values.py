"""Write reference_shaders/colour/expected-values.npz: colour-science's values, shipped.

    .venv/bin/python scripts/colour_values.py

Run it when colour-science, the grids or the pictures of the colour-models lab change;
tests/colour/test_shipped_values.py fails until then.
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from grader.colour import expected  # noqa: E402
from grader.colour.shipped import compute_table  # noqa: E402

table = compute_table()
path = expected.shipped_path()
np.savez_compressed(path, **table)
print(f"wrote {path}: {len(table)} arrays, {path.stat().st_size / 1e6:.2f} MB")
