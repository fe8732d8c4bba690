"""Seeded mutations of a good submission zip: random bytes and random values in the zip's own fields.

Each mutation is one of the ways a careless hand, a flaky upload or an
attacker changes an archive: bytes flipped anywhere or inside a compressed
stream, the file cut short or padded, and the fields of the local headers, the
central directory and its end record (version needed, flags, compression
method, CRC, sizes, name and extra lengths, offsets, entry counts) set to
random or extreme values, names rewritten with random bytes.
"""
from __future__ import annotations

import random
import struct
import zipfile
from dataclasses import dataclass
from pathlib import Path

# (offset in the record, struct format) of the fields worth breaking
LOCAL_FIELDS = {"version": (4, "<H"), "flags": (6, "<H"), "method": (8, "<H"), "crc": (14, "<I"),
                "compressed": (18, "<I"), "size": (22, "<I"), "name_len": (26, "<H"), "extra_len": (28, "<H")}
CENTRAL_FIELDS = {"made_by": (4, "<H"), "version": (6, "<H"), "flags": (8, "<H"), "method": (10, "<H"),
                  "crc": (16, "<I"), "compressed": (20, "<I"), "size": (24, "<I"), "name_len": (28, "<H"),
                  "extra_len": (30, "<H"), "comment_len": (32, "<H"), "external": (38, "<I"), "offset": (42, "<I")}
END_FIELDS = {"entries_disk": (8, "<H"), "entries": (10, "<H"), "cd_size": (12, "<I"), "cd_offset": (16, "<I"),
              "comment_len": (20, "<H")}


@dataclass(frozen=True)
class Mutation:
    name: str  # what was done, for the failure message
    data: bytes


def _records(data: bytes, signature: bytes) -> list[int]:
    out, at = [], data.find(signature)
    while at >= 0:
        out.append(at)
        at = data.find(signature, at + 1)
    return out


def _extreme(rng: random.Random, fmt: str) -> int:
    top = 0xFFFF if fmt == "<H" else 0xFFFFFFFF
    return rng.choice([0, 1, top, top - 1, rng.randrange(top + 1), 0x7FFF, 20, 45, 63, 99])


def _set_field(rng: random.Random, data: bytearray, records: list[int], fields: dict, label: str) -> str:
    at = rng.choice(records)
    key = rng.choice(sorted(fields))
    off, fmt = fields[key]
    if at + off + struct.calcsize(fmt) > len(data):
        return f"{label}.{key}: record too short"
    value = _extreme(rng, fmt)
    struct.pack_into(fmt, data, at + off, value)
    return f"{label}.{key}={value}"


def mutate(good: bytes, rng: random.Random) -> Mutation:
    """One random mutation of the zip ``good``."""
    data = bytearray(good)
    locals_ = _records(good, b"PK\x03\x04")
    centrals = _records(good, b"PK\x01\x02")
    end = _records(good, b"PK\x05\x06")
    kind = rng.choice(["flip", "flip-stream", "truncate", "pad", "local", "central", "end", "name", "insert"])
    if kind == "flip":
        spots = [rng.randrange(len(data)) for _ in range(rng.randint(1, 8))]
        for i in spots:
            data[i] ^= rng.randint(1, 255)
        what = f"flip bytes at {spots}"
    elif kind == "flip-stream":
        with zipfile.ZipFile(__import__("io").BytesIO(good)) as zf:
            info = rng.choice(zf.infolist())
        start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
        spots = [start + rng.randrange(max(1, info.compress_size)) for _ in range(rng.randint(1, 6))]
        for i in spots:
            data[i] ^= rng.randint(1, 255)
        what = f"flip {info.filename} stream bytes at {spots}"
    elif kind == "truncate":
        n = rng.randrange(len(data))
        data = data[:n]
        what = f"truncate to {n} bytes"
    elif kind == "pad":
        data += bytes(rng.randrange(256) for _ in range(rng.randint(1, 4096)))
        what = "random bytes appended"
    elif kind == "insert":
        at = rng.randrange(len(data))
        data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
        what = f"random bytes inserted at {at}"
    elif kind == "local":
        what = _set_field(rng, data, locals_, LOCAL_FIELDS, "local")
    elif kind == "central":
        what = _set_field(rng, data, centrals, CENTRAL_FIELDS, "central")
    elif kind == "end":
        what = _set_field(rng, data, end, END_FIELDS, "end")
    else:  # an entry's name (central directory) rewritten with random bytes, including / . \ and NUL
        at = rng.choice(centrals)
        n = struct.unpack_from("<H", data, at + 28)[0]
        alphabet = b"/\\.\x00:abc\xff\xe9 "
        name = bytes(rng.choice(alphabet) for _ in range(n))
        data[at + 46:at + 46 + n] = name
        what = f"central name={name!r}"
    return Mutation(f"{kind}: {what}", bytes(data))


def mutations(good: bytes, seed: int, count: int) -> list[Mutation]:
    rng = random.Random(seed)
    return [mutate(good, rng) for _ in range(count)]


def write_mutations(folder: Path, good: bytes, seed: int, count: int) -> dict[str, Mutation]:
    """``m00.zip`` ... in ``folder``; file name -> its mutation."""
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for i, m in enumerate(mutations(good, seed, count)):
        name = f"m{i:02}.zip"
        (folder / name).write_bytes(m.data)
        out[name] = m
    return out


def random_name(rng: random.Random, taken: set[bytes]) -> bytes:
    """A submission file name an LMS or a student could produce: any bytes but / and NUL, ending in .zip."""
    alphabet = [*b"abcXYZ019 -_.,'()~", 0xE9, 0xC3, 0xA9, 0xFF, 0x1B, 0x7F, *"日".encode()]
    while True:
        stem = bytes(rng.choice(alphabet) for _ in range(rng.randint(0, 12)))
        name = stem + rng.choice([b".zip", b".ZIP", b".Zip"])
        if name not in taken and name.lower() not in {t.lower() for t in taken}:
            taken.add(name)
            return name
