"""What a stored result was graded with, beyond the student's files: the lab as it was, the interface profile.

A batch keeps results across runs, so it must know when a kept result no
longer stands for what a new run would give:

* ``lab_fingerprint``: one SHA-256 over the lab's folder and every file of the
  scenes/ and reference_shaders/ folders it is graded from (the course's and
  the built-in ones), with glgrade's version.  A ``lab-error`` result (the
  teacher's fault) is graded again once this changes: the teacher fixed the
  lab.  It is deliberately broad (any scene of those folders counts, used or
  not): a fix that the fingerprint missed would leave a lab error standing
  for good, while a change it over-counts only regrades the lab errors.
* ``interface_identity``: the profile's name and a hash of what it maps
  (``learnopengl#3f09c2d1a6b4``), the same whether the profile came from the
  lab's ``[interface]`` or from ``--interface``, and different when a
  profile file of the same name was edited.  Results graded through two
  profiles are never mixed in one batch folder (batch.py).
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..model.interface import InterfaceProfile
from ..model.lab import LabSpec

_CHUNK = 1 << 16


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(_CHUNK), b""):
                h.update(block)
    except OSError as exc:  # an unreadable file is part of what the lab is, as that
        return f"unreadable:{exc.errno}"
    return h.hexdigest()


def _tree(root: Path, skip: frozenset[Path] = frozenset()) -> list[tuple[str, str]]:
    """(relative path, content hash) of every regular file under ``root``; symlinked folders and ``skip``
    are not entered."""
    found = []
    for folder, dirs, files in os.walk(root, followlinks=False):
        dirs[:] = sorted(d for d in dirs if (Path(folder) / d).resolve() not in skip)
        for name in sorted(files):
            path = Path(folder) / name
            if path.is_file():
                found.append((path.relative_to(root).as_posix(), _file_digest(path)))
    return found


def lab_fingerprint(lab: LabSpec, skip=()) -> str:
    """SHA-256 (hex) of the lab as glgrade would grade with it now (see the module docstring).

    ``skip``: folders left out (the batch's own --out, should a teacher put it inside the lab).
    """
    skipped = frozenset(Path(p).resolve() for p in skip)
    from .. import __version__
    from ..io.locations import reference_dirs, scenes_dirs

    parts: list = [["glgrade", __version__]]
    folders = [("lab", Path(lab.root))]
    folders += [(f"scenes/{i}", d) for i, d in enumerate(scenes_dirs())]
    folders += [(f"reference_shaders/{i}", d) for i, d in enumerate(reference_dirs())]
    for label, folder in folders:
        parts.append([label, _tree(folder, skipped) if folder.is_dir() else "missing"])
    return hashlib.sha256(json.dumps(parts, separators=(",", ":")).encode()).hexdigest()


def _canonical(profile: InterfaceProfile) -> dict:
    """What a profile maps, independent of its description, its file's path and the order of its keys."""
    return {
        "space": profile.space,
        "bindings": sorted([b.quantity, b.name, b.type, b.encoding or ""] for b in profile.bindings),
        "max_lights": profile.max_lights,
        "fixed_lights": profile.fixed_lights,
        "assume": sorted([q, repr(v)] for q, v in profile.assume),
        "constants": sorted([u, repr(v)] for u, v in profile.constants),
        "builtin_state": profile.builtin_state,
        "glsl_es": profile.glsl_es,
    }


def interface_identity(lab: LabSpec) -> str:
    """``name#hash`` of the profile ``lab``'s students are graded through; "" for a lab whose kind has none (colour)."""
    from ..io.lab_kinds import KINDS

    if not KINDS[lab.kind].interface:
        return ""
    profile = lab.interface
    if profile is None:
        from ..io.profiles import load_profile

        profile = load_profile(None)  # glgrade's own
    digest = hashlib.sha256(json.dumps(_canonical(profile), sort_keys=True).encode()).hexdigest()
    return f"{profile.name}#{digest[:12]}"


def interface_name(identity: str) -> str:
    """The profile's name in an identity, for messages."""
    return identity.split("#", 1)[0] if identity else "(none)"
