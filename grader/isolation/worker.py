"""The child process that runs untrusted shaders: ``python -m grader.isolation.worker``.

It keeps one GradingSession (GL context, reference and mutant programs,
scene renders) warm and grades the jobs it reads from stdin, one JSON
object per line, answering with JSON lines on its own protocol stream:

    -> {"job": "id", "lab": "labs/normals", "folder": "...", "include_hidden": false,
        "seed": null, "artifacts": null, "diagnose": true, "passed_images": true,
        "repair_budget": null, "show_edits": false, "interface": "..." (only when asked)}
       (sandbox.py's make_job writes it from a GradingRequest, request_of_job reads it back)
    <- {"type": "ready", "renderer": "..."}                (once, at start)
    <- {"type": "fatal", "message": "..."}                 (instead of ready: no GL context; exit 3)
    <- {"type": "check", "job": "id", "check": {...}}      (each check as it finishes)
    <- {"type": "result", "job": "id", "result": {...}}
    <- {"type": "error", "job": "id", "kind": "submission" | "lab" | "grader", "message": "..."}

"lab": the lab's own files are wrong (the teacher's fault); "grader": an
exception of glgrade's own code, MemoryError included (the grader's fault,
retried by the parent in a fresh worker, see sandbox.run_with_retry).

The protocol stream is a private copy of the original stdout; fd 1 itself is
pointed at stderr so that nothing a driver prints can corrupt it.
"""
from __future__ import annotations

import json
import os
import sys
import traceback

from ..model.result import check_to_dict, dumps  # strict JSON, the results' own codec


def _protocol_stream():
    fd = os.dup(1)
    os.dup2(2, 1)
    return os.fdopen(fd, "w", buffering=1, encoding="utf-8")


def main() -> int:
    out = _protocol_stream()

    def send(obj) -> None:
        out.write(dumps(obj) + "\n")
        out.flush()

    from ..io import cache_files
    from ..io.labs import load_lab
    from ..model.errors import GraderError, SceneError, SubmissionError
    from ..grading.session import GradingSession
    from .sandbox import request_of_job
    from .spawn import worker_slot

    try:
        session = GradingSession(worker_slot=worker_slot(os.environ))
    except GraderError as exc:
        send({"type": "fatal", "message": str(exc)})
        return 3
    send({"type": "ready", "renderer": session.renderer})
    from ..gl.context import RENDERER_ENV, lab_renderer_choice, renderer_choice

    # --renderer or GLGRADE_RENDERER, as this worker was started with them: they come before a
    # lab's own renderer key, so only without them does a lab move the worker to its renderer.
    explicit = os.environ.get(RENDERER_ENV) or None
    current = renderer_choice(explicit)
    labs = {}
    for line in sys.stdin:
        if not line.strip():
            continue
        job = json.loads(line)
        jid = job.get("job")
        try:
            # A cache root inside the submission's folder (or holding it) would be filled by
            # the student's files, which count as the grader's own: not used from here on.
            cache_files.exclude(job["folder"])
            # One load per lab and profile in this worker's life (a batch sends the same pair each time).
            key = (job["lab"], job.get("interface"))
            if key not in labs:
                lab = labs.get((job["lab"], None)) or load_lab(job["lab"])
                if job.get("interface"):  # --interface overrides the lab's own profile
                    from ..io.profiles import load_profile

                    lab = lab.with_interface(load_profile(job["interface"]), job["interface"])
                labs[key] = lab
            wanted = lab_renderer_choice(labs[key].renderer, explicit)
            if wanted != current:  # one GL context per process: the old one goes first
                session.close()
                session.ctx.release()
                os.environ[RENDERER_ENV] = current = wanted  # a compatibility context then follows it too
                session = GradingSession()
            result = session.grade(
                request_of_job(job, labs[key]), job["folder"],
                on_check=lambda c: send({"type": "check", "job": jid, "check": check_to_dict(c, images=True)}),
            )
            send({"type": "result", "job": jid, "result": result.to_dict(images=True)})
        except SubmissionError as exc:
            send({"type": "error", "job": jid, "kind": "submission", "message": str(exc)})
        except SceneError as exc:  # a lab, scene or catalogue file: the teacher's to fix
            send({"type": "error", "job": jid, "kind": "lab", "message": str(exc)})
        except Exception as exc:  # a grader bug must not cost the batch its worker silently
            send({"type": "error", "job": jid, "kind": "grader",
                  "message": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()})
    session.close()
    # Release the GL context here (Mesa then finishes writing its shader cache), then
    # leave without the interpreter's teardown of every module: that was most of the
    # 0.1-0.2 s the parent waited for a finished worker to exit.
    session.ctx.release()
    out.flush()
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
