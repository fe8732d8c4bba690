"""``glgrade submit``: a zip of the lab's files with a manifest a teacher can verify."""
from __future__ import annotations

import hashlib
import json
import zipfile
from datetime import datetime, timezone
from pathlib import Path

from .. import __version__
from ..model.lab import LabSpec
from ..model.result import SubmissionResult

MANIFEST = "manifest.json"


def write_bundle(lab: LabSpec, folder: Path, result: SubmissionResult, output: Path) -> Path:
    """Pack exactly the lab's files; the manifest holds their sha256, the versions and the local result."""
    folder, output = Path(folder), Path(output)
    files = {}
    with zipfile.ZipFile(output, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in lab.files:
            data = (folder / name).read_bytes()
            files[name] = hashlib.sha256(data).hexdigest()
            zf.writestr(name, data)
        manifest = {
            "lab": lab.id,
            "grader_version": __version__,
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "files": files,
            "result": result.to_dict(),
        }
        zf.writestr(MANIFEST, json.dumps(manifest, indent=2))
    return output


def verify_bundle(path: Path) -> list[str]:
    """Problems found in a bundle (empty when every file matches its manifest hash)."""
    problems = []
    with zipfile.ZipFile(path) as zf:
        manifest = json.loads(zf.read(MANIFEST))
        for name, digest in manifest["files"].items():
            try:
                actual = hashlib.sha256(zf.read(name)).hexdigest()
            except KeyError:
                problems.append(f"{name}: missing from the bundle")
                continue
            if actual != digest:
                problems.append(f"{name}: sha256 differs from the manifest")
    return problems
