"""TOML text parsed once: each file's parse kept as JSON in glgrade's disk cache.

tomllib is pure Python.  Importing it and parsing the files one ``glgrade check`` reads
(the lab, its scenes, their materials) took 15-20 ms of a cold worker's start, on the way
to its first picture, and as long again in the command-line process beside it; JSON is
read in C.  An entry is named by the SHA-256 of the text (and of the Python version, whose
tomllib parsed it: a later one may accept what an earlier one refuses) and holds the text
itself, which must be the same, character for character, for the entry to be used: an
entry made by this module is never used for another text, whatever its name.  The parse it
holds is not checked again; what keeps a forged one out is the folder's privacy and the
install's MAC on every entry, as for every folder of the cache (``toml/``; cache_files.py).

Text that is not valid TOML is parsed, and refused, every time.  A parse JSON cannot
hold exactly (TOML's dates and times) is not kept; every other value is: JSON keeps
integers of any size, floats by their shortest repr (so exactly), and NaN and the
infinities.
"""
from __future__ import annotations

import hashlib
import json
import sys

from . import cache_files

FORMAT = "glgrade-toml-1"
SUFFIX = ".json"
MAX_ENTRY_BYTES = 16 * 1024 * 1024  # far above any lab's file; a bigger entry is not ours


class TOMLSyntaxError(ValueError):
    """The text is not valid TOML; the message is tomllib's (with the line and column)."""


def loads(text: str) -> dict:
    """``tomllib.loads(text)``, from the cache when this very text was parsed before."""
    key = hashlib.sha256(f"{FORMAT}|python {sys.version_info[0]}.{sys.version_info[1]}|".encode()
                         + text.encode("utf-8", "surrogatepass")).hexdigest()
    folder = cache_files.usable_folder("toml", create=False)
    if folder is not None:
        got = _load(folder, key, text)
        if got is not None:
            return got
    import tomllib  # only on a miss: its import is most of what the cache saves

    try:
        value = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TOMLSyntaxError(str(exc)) from None
    except RecursionError:  # tomllib parses nested arrays and tables by recursion
        raise TOMLSyntaxError("values nested too deeply to be read (arrays or inline tables inside one another "
                              f"hundreds of times; Python's limit is {sys.getrecursionlimit()} levels in all)") from None
    _store(key, text, value)
    return value


def _load(folder, key: str, text: str) -> dict | None:
    data = cache_files.read_entry(folder / f"{key}{SUFFIX}", MAX_ENTRY_BYTES)
    if data is None:
        return None
    try:
        entry = json.loads(data)
    except (ValueError, RecursionError):  # damaged, or nested past the parser's depth: a miss, written again
        return None
    if (not isinstance(entry, dict) or entry.get("format") != FORMAT or entry.get("key") != key
            or entry.get("text") != text or not isinstance(entry.get("value"), dict)):
        return None
    return entry["value"]


def _store(key: str, text: str, value: dict) -> None:
    try:
        data = json.dumps({"format": FORMAT, "key": key, "text": text, "value": value}).encode("utf-8")
    except (TypeError, ValueError, RecursionError):  # a date or time (or nesting JSON cannot write): not kept
        return
    folder = cache_files.usable_folder("toml", create=True)
    if folder is not None:
        cache_files.write_entry(folder, f"{key}{SUFFIX}", data, SUFFIX)
