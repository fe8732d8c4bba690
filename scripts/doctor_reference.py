"""Write the render `glgrade doctor` compares against (reference_shaders/doctor/), on llvmpipe.

    .venv/bin/python scripts/doctor_reference.py

Run it when the reference shaders or the doctor's scene change; tests/drivers/test_doctor.py
fails until then.
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from grader.commands.doctor import write_shipped_reference  # noqa: E402
from grader.gl.context import create_context, renderer_info  # noqa: E402

ctx = create_context(renderer="software")
info = renderer_info(ctx)
if not info.renderer.startswith("llvmpipe"):
    sys.exit(f"the shipped render is llvmpipe's; this is {info.renderer} (unset GALLIUM_DRIVER)")
print(f"wrote {write_shipped_reference(ctx)} on {info}")
