"""A generated class of real submissions for the batch tests and the throughput benchmark.

Every submission is built from the repository's own shaders: the example
submission, the reference shaders with ``#include "lighting.glsl"`` inlined,
and faulty, non-compiling, hanging and hostile variants of them.
"""
from __future__ import annotations

import io
import os
import shutil
import stat
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LAB = "lighting-terms"
DIFFUSE_FIND = "max(nDotL, 0.0) * material.diffuse.rgb"
MAIN_BODY = "fragColour = lightColour(eyePosition, normalize(eyeNormal));"


def reference_files() -> dict[str, str]:
    """phong.vert / phong.frag of the reference, with lighting.glsl inlined (a correct submission)."""
    lighting = (ROOT / "reference_shaders" / "lighting.glsl").read_text()
    out = {}
    for name in ("phong.vert", "phong.frag"):
        text = (ROOT / "reference_shaders" / name).read_text()
        out[name] = text.replace('#include "lighting.glsl"', lighting)
    assert "#include" not in out["phong.frag"]
    return out


def _patched(find: str, replace: str) -> dict[str, str]:
    files = reference_files()
    assert files["phong.frag"].count(find) == 1, find
    files["phong.frag"] = files["phong.frag"].replace(find, replace)
    return files


def faulty_files() -> dict[str, str]:
    """Diffuse term not clamped: diagnosed as diffuse-not-clamped."""
    return _patched(DIFFUSE_FIND, "nDotL * material.diffuse.rgb")


def syntax_error_files() -> dict[str, str]:
    return _patched(MAIN_BODY, "fragColour = lightColour(eyePosition, normalize(eyeNormal))")  # no ';'


def endless_loop_files() -> dict[str, str]:
    """A fragment shader that does not finish in any sensible time limit.

    Its result feeds the output, so the compiler cannot remove the loop.
    llvmpipe ends a loop after 65535 iterations, so each iteration is made
    expensive (64 dependent transcendental steps): minutes per picture.
    """
    loop = ("#define SPIN spin = spin * 1.0000001 + sin(spin) * 1e-7 + gl_FragCoord.x;\n"
            "#define SPIN4 SPIN SPIN SPIN SPIN\n"
            "#define SPIN16 SPIN4 SPIN4 SPIN4 SPIN4\n"
            "    float spin = 0.0;\n"
            "    for (;;) { SPIN16 SPIN16 SPIN16 SPIN16 if (spin < -1.0) break; }\n")
    return _patched(MAIN_BODY, loop + "    fragColour = lightColour(eyePosition, normalize(eyeNormal)) + vec4(spin);")


def macro_bomb_files(levels: int = 30) -> dict[str, str]:
    """A preprocessor bomb: each macro doubles the one before, 2**levels tokens in the end."""
    bomb = "#define A0 x x\n" + "".join(f"#define A{i + 1} A{i} A{i}\n" for i in range(levels)) + f"float bomb = A{levels};\n"
    return _patched("#version 330 core\n", "#version 330 core\n" + bomb)


def write_folder(folder: Path, files: dict[str, str | bytes]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (folder / name).write_bytes(text.encode() if isinstance(text, str) else text)
    return folder


def _zip_bytes(entries) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for entry in entries:
            if isinstance(entry, zipfile.ZipInfo):
                zf.writestr(entry, b"/etc/passwd")
            else:
                name, data = entry
                zf.writestr(name, data)
    return buf.getvalue()


def symlink_entry(name: str, target: str = "/etc/passwd") -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name)
    info.create_system = 3
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return info


def write_zip(path: Path, entries) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(_zip_bytes(entries))
    return path


def huge_zip(path: Path, mb: int = 50) -> Path:
    """The correct shaders and ``mb`` MB of zeros (a few tens of KB compressed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, text in reference_files().items():
            zf.writestr(name, text)
        with zf.open("zeros.bin", "w", force_zip64=True) as f:
            block = bytes(1 << 20)
            for _ in range(mb):
                f.write(block)
    return path


# student -> what the batch must find
EXPECTED = {
    "alice": {"score": "full"},                     # the example submission
    "bob": {"score": "full"},                       # the reference, inlined
    "carol": {"diagnosis": "diffuse-not-clamped"},
    "dave": {"verdicts": {"compile-error"}},
    # The endless loop: both verdicts are true of it.  On a quiet machine the pace sample (CPU
    # seconds, load-blind) says too-slow within a second or two; on a loaded one the wall clock
    # before that sample (a cold worker, compiles, references) can pass the time limit first.
    "erin": {"verdicts": {"too-slow", "timeout"}},
    "frank": {"verdicts": {"timeout", "crash"}},    # the macro bomb: hangs or dies
    "mallory": {"verdicts": {"bad-archive"}},       # ../evil and /abs paths
    "nested": {"score": "full"},                    # a zip whose only entry is a folder
    "parcel": {"score": "full"},                    # a folder holding one zip
    "linky": {"score": "full"},                     # a zip with a symlink entry (skipped)
    "hugo": {"verdicts": {"bad-archive"}},          # 50 MB of zeros
    "zoe": {"score": "full"},                       # a non-UTF-8 file name next to the shaders
}


def make_class(root: Path, *, hostile: bool = True) -> Path:
    """SUBMISSIONS for lab lighting-terms in ``root``; ``hostile=False``: only alice, bob and carol."""
    root.mkdir(parents=True, exist_ok=True)
    shutil.copytree(ROOT / "examples" / "submissions" / "phong-correct", root / "alice")
    write_folder(root / "bob", reference_files())
    write_folder(root / "carol", faulty_files())
    if not hostile:
        return root
    write_folder(root / "dave", syntax_error_files())
    write_folder(root / "erin", endless_loop_files())
    write_folder(root / "frank", macro_bomb_files())
    ref = reference_files()
    write_zip(root / "mallory.zip", [*ref.items(), ("../evil.txt", "escaped"), ("/tmp/glgrade-abs-evil.txt", "abs")])
    write_zip(root / "nested.zip", [(f"nested/{n}", t) for n, t in ref.items()])
    parcel = root / "parcel"
    parcel.mkdir()
    write_zip(parcel / "submission.zip", list(ref.items()))
    write_zip(root / "linky.zip", [*ref.items(), symlink_entry("passwd")])
    huge_zip(root / "hugo.zip")
    zoe = write_folder(root / "zoe", ref)
    (zoe / os.fsdecode(b"caf\xe9 notes.txt")).write_bytes(b"written on a Latin-1 system\n")
    return root


# -- damaged zips (a careless hand or a flaky upload) ----------------------------------


def _entry_data_offset(data: bytes, info: zipfile.ZipInfo) -> int:
    """Where the compressed bytes of ``info`` start (after its local header)."""
    name_len, extra_len = int.from_bytes(data[info.header_offset + 26:info.header_offset + 28], "little"), \
        int.from_bytes(data[info.header_offset + 28:info.header_offset + 30], "little")
    return info.header_offset + 30 + name_len + extra_len


def flipped_deflate_zip(path: Path, files: dict[str, str], entry: str = "phong.frag", count: int = 12) -> Path:
    """A zip of ``files`` whose ``entry`` has ``count`` bytes of its deflate stream inverted (zlib.error on read)."""
    write_zip(path, list(files.items()))
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as zf:
        info = zf.getinfo(entry)
    start = _entry_data_offset(bytes(data), info) + 2
    for i in range(start, start + count):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))
    return path


def version_needed_zip(path: Path, files: dict[str, str], version: int = 99) -> Path:
    """A zip whose first central-directory entry needs zip version ``version / 10`` (NotImplementedError)."""
    write_zip(path, list(files.items()))
    data = bytearray(path.read_bytes())
    central = data.index(b"PK\x01\x02")
    data[central + 6:central + 8] = version.to_bytes(2, "little")
    path.write_bytes(bytes(data))
    return path
