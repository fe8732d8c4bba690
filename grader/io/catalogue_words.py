"""Babel's extractor for the sentences a mistake catalogue gives (its ``message`` keys).

A catalogue is data (``reference_shaders/mutants/catalogue.toml``, the colour lab's
``mutants.toml``), not code, so ``pybabel extract`` reads it through this function
(babel.cfg's ``[extractors]``).  Each message is extracted as diagnose/match.py says it
(model/message.py's ``literal``: its braces doubled), so that the catalogue entry is the
id the report looks up.
"""
from __future__ import annotations

import tomllib
from typing import Any, Iterator


def extract(fileobj, keywords, comment_tags, options) -> Iterator[tuple[int, str, str, list[str]]]:
    text = fileobj.read().decode("utf-8")
    data = tomllib.loads(text)
    lines = text.splitlines()
    for entry in _entries(data):
        message = entry.get("message")
        if not isinstance(message, str):
            # a repair pattern's kind of change (repairs.toml's [[wrap]] and [[rewrite]]): a
            # template whose fields the search fills in (diagnose/repairs.py), so not doubled
            kind = entry.get("kind")
            if isinstance(kind, str) and "id" in entry:
                line = next((i for i, ln in enumerate(lines, start=1) if str(entry["id"]) in ln), 0)
                yield line, "", kind, [f"repair {entry['id']}"]
            continue
        # the line that names the mistake, for the catalogue's comments
        line = next((i for i, ln in enumerate(lines, start=1) if str(entry.get("id")) in ln and "id" in ln), 0)
        yield line, "", message.replace("{", "{{").replace("}", "}}"), [f"mistake {entry.get('id')}"]


def _entries(data: Any) -> Iterator[dict]:
    if isinstance(data, dict):
        if ("message" in data or "kind" in data) and "id" in data:
            yield data
        for value in data.values():
            yield from _entries(value)
    elif isinstance(data, list):
        for value in data:
            yield from _entries(value)
