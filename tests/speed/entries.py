"""Reading and writing the disk cache's entries as a test needs: an entry's content behind its
MAC line, and entries planted with this install's MAC (to reach the parsers behind it, as only
the grader itself could) or forged without it (as anyone who cannot read the secret must)."""
from __future__ import annotations

from pathlib import Path

from grader.io import cache_files


def content(entry: Path) -> bytes:
    """The entry's content, its MAC checked."""
    payload = cache_files.unseal(entry.name, entry.read_bytes(), cache_files.install_secret(create=False))
    assert payload is not None, f"{entry} does not carry this install's MAC"
    return payload


def plant(entry: Path, payload: bytes) -> None:
    """``payload`` as ``entry``, sealed with this install's secret: what the grader would write."""
    entry.write_bytes(cache_files.seal(entry.name, payload, cache_files.install_secret(create=True)))


def forge(entry: Path, payload: bytes, secret: bytes = b"f" * cache_files.SECRET_BYTES) -> None:
    """``payload`` as ``entry``, sealed with a secret that is not this install's."""
    entry.write_bytes(cache_files.seal(entry.name, payload, secret))
