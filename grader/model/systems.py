"""Where glgrade cannot grade: what a student on another operating system does instead.

Plain text and the standard library only: gl/context.py gives it when EGL is missing, and
isolation/spawn.py (imported before a worker starts, so kept to the standard library) when
a worker's sandbox cannot be made at all (native Windows).
"""
from __future__ import annotations

from typing import Optional

# Where EGL and Mesa do not exist: what a student does instead (README, "Operating systems").
OTHER_SYSTEMS = {
    "darwin": ("macOS has no EGL and no Mesa, so glgrade cannot render on it directly. Grade in a Linux "
               "container, where Mesa's llvmpipe renders exactly as on the course's server:\n"
               "  docker run --rm -it -v \"$PWD\":/work -w /work python:3.12 sh -c \"apt-get update && "
               "apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 && pip install glgrade && "
               "glgrade check LAB my-shaders/\"\n"
               "(pip install your course's glgrade wheel instead where glgrade is not on your package index; "
               "or push to the course's CI, which grades on Linux)"),
    "win32": ("On Windows, run glgrade inside WSL2 (Ubuntu): wsl --install, then in Ubuntu: "
              "sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 python3-venv, and pip install "
              "glgrade in a venv. glgrade grades there on Mesa's software renderer, not on WSL's d3d12 GPU driver."),
}


def other_system_hint(platform: str) -> Optional[str]:
    """What to do on ``platform`` (sys.platform) where it has no EGL or Mesa; None elsewhere."""
    for prefix, text in OTHER_SYSTEMS.items():
        if platform.startswith(prefix) or (prefix == "win32" and platform == "cygwin"):
            return text
    return None
