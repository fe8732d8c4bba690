"""Which seed a run varies its hidden checks from (model/variation.py varies them).

Apart from variation.py, which needs NumPy, so that the command line can choose a
seed without importing NumPy: ``glgrade check``'s own process never draws.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Optional

if TYPE_CHECKING:
    from .request import GradingOptions

# The seed of one local run with the hidden checks when none is given: fixed, so that
# a teacher's run repeats (a batch or a platform picks a random one and records it).
LOCAL_SEED = 0


def local_seed(options: "GradingOptions") -> Optional[int]:
    """The seed of a local ``glgrade check``: the one asked for, else LOCAL_SEED when the hidden
    checks run, else none (the visible checks never vary)."""
    if options.seed is not None:
        return int(options.seed)
    return LOCAL_SEED if options.include_hidden else None

# A seed is stored as an SQLite INTEGER (64-bit signed) and drawn from by NumPy, which
# refuses negative seeds: so a whole number from 0 to 2**63 - 1.
MAX_SEED = 2**63 - 1


def seed_problem(seed) -> Optional[str]:
    """Why ``seed`` is not a seed of glgrade's, or None when it is one."""
    if isinstance(seed, bool) or not isinstance(seed, int):
        return f"{seed!r} is not a whole number"
    if not 0 <= seed <= MAX_SEED:
        return f"{seed} is outside 0 to 2**63 - 1 ({MAX_SEED}), the seeds a result can record"
    return None
