"""Which seed a run varies its hidden checks from (model/variation.py varies them).

Apart from variation.py, which needs NumPy, so that the command line can choose a
seed without importing NumPy: ``glgrade check``'s own process never draws.
"""
from __future__ import annotations

from typing import Optional

# The seed of one local run with the hidden checks when none is given: fixed, so that
# a teacher's run repeats (a batch or a platform picks a random one and records it).
LOCAL_SEED = 0


def local_seed(seed: Optional[int], include_hidden: bool) -> Optional[int]:
    """The seed of a local ``glgrade check``: the given one, else LOCAL_SEED when the hidden
    checks run, else none (the visible checks never vary)."""
    if seed is not None:
        return int(seed)
    return LOCAL_SEED if include_hidden else None
