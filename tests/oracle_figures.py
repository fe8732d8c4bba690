"""The oracle tests' measured figures as tables (build/test-figures/oracle-figures.txt and .json).

Rows are recorded in whichever process runs the test: without xdist the run writes the
tables at its end (tests/oracles/conftest.py); with xdist each worker leaves its share as
``oracle-figures.<worker>.json`` and the controller merges the shares (tests/conftest.py).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

SHARE = "oracle-figures.*.json"


def figures_folder(config) -> Path:
    """Where the measured figures go: ``$GLGRADE_TEST_ARTIFACTS``, else build/test-figures/ (git-ignored)."""
    root = os.environ.get("GLGRADE_TEST_ARTIFACTS")
    return Path(root) if root else Path(config.rootpath) / "build" / "test-figures"


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.2e}"
    return str(v)


def figure_tables(rows) -> list[str]:
    lines = []
    for oracle in sorted({r["oracle"] for r in rows}):
        mine = [r for r in rows if r["oracle"] == oracle]
        columns = ["scene"] + [k for k in mine[0] if k not in ("oracle", "scene")]
        table = [[_fmt(r.get(c, "")) for c in columns] for r in sorted(mine, key=lambda r: r["scene"])]
        widths = [max(len(c), *(len(row[i]) for row in table)) for i, c in enumerate(columns)]
        lines.append(f"{oracle}:")
        lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(columns, widths)).rstrip())
        lines.extend("  " + "  ".join(v.ljust(w) for v, w in zip(row, widths)).rstrip() for row in table)
    return lines


def write_tables(rows, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "oracle-figures.txt").write_text("\n".join(figure_tables(rows)) + "\n")
    (folder / "oracle-figures.json").write_text(json.dumps(rows, indent=1, default=float))


def write_share(rows, folder: Path, worker: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"oracle-figures.{worker}.json").write_text(json.dumps(rows, default=float))


def clear_shares(folder: Path) -> None:
    """An earlier run's shares, which must not be merged into this run's tables."""
    for share in folder.glob(SHARE):
        share.unlink()


def merge_shares(folder: Path) -> list:
    """The workers' rows, in one table; the shares are removed once merged."""
    rows = []
    for share in sorted(folder.glob(SHARE)):
        rows += json.loads(share.read_text())
        share.unlink()
    if rows:
        write_tables(rows, folder)
    return rows


def print_tables(terminalreporter, rows, folder: Path) -> None:
    terminalreporter.write_sep("=", f"oracle figures (measured; also in {folder}/oracle-figures.txt)")
    for line in figure_tables(rows):
        terminalreporter.write_line(line)
