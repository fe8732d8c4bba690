"""Similar submissions in a class: token fingerprints with winnowing, on normalised GLSL.

Every pair of a class is compared on what the code *is*, not how it is written:

1. each of the lab's files is split into tokens by Pygments' GLSL lexer (the lexer
   copydetect itself uses) and normalised: comments and layout dropped; a name the
   student chose is one symbol, whatever it is (``nDotL``, ``lambert``, ``x``), while a
   name the lab fixes is kept (those in its starter and reference shaders: uniforms,
   attributes, struct fields, the GLSL built-ins the references call), since no renaming
   reaches it; a number is its value (``1.0``, ``1.``, ``1.0f`` and ``10e-1`` are one
   literal); keywords, operators and punctuation stay as they are;
2. each normalised token is one character of a private alphabet; every ``K`` tokens are
   hashed (BLAKE2, the same in every process) and copydetect winnows the hashes (the robust
   winnowing of Schleimer, Wilkerson and Aiken, as MOSS does) into fingerprints;
3. what says nothing about two students is left out: the fingerprints of the lab's
   starter files, and those that more than ``COMMON_SHARE`` of the class has (the
   interface's declarations every student writes, the lecture's formulas, as MOSS's
   ``-m``);
4. per pair, copydetect's overlap: the share of each one's fingerprinted tokens that the
   other has too, and where (mapped back to the characters of the files as submitted).

A pair is listed when both share at least ``THRESHOLD`` of their fingerprinted tokens
with the other, or one of them ``THRESHOLD_ONE``.  Reordered
functions, renamed variables and rewritten comments change nothing of the fingerprints
but the few k-grams across a seam.  Similar is all it says (docs/batch.md).
"""
from __future__ import annotations

import hashlib
import re
from collections import Counter
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterable, Mapping, Optional, Sequence

from ..model.similarity import SharedRegion, SimilarPair, SimilarSide

K = 12  # tokens per k-gram: about one statement (`float d = max(dot(n, l), 0.0);` is 16)
WINDOW = 4  # winnowing window: every run of K + WINDOW - 1 shared tokens is found
# Listed when both share this much of their fingerprinted tokens with the other, or one of
# them this much more (all of it copied, with code added).  On the tests' generated class of
# 30 (tests/batch/similar_class.py) independent solutions reach 0.60 both and 0.69 one, the
# near-copies 0.81 both and 0.96 one or more (docs/batch.md).
THRESHOLD = 0.7
THRESHOLD_ONE = 0.9
COMMON_SHARE = 0.2  # a fingerprint more than this share of the class has is nobody's own
COMMON_AT_LEAST = 4  # ... and never one that only this many or fewer have
MAX_FILE_CHARS = 256 * 1024  # what a shader file may be (larger files were refused at intake)

# One GLSL literal as written: the lexer splits `1.0f` and `1e-3` into several tokens.
_NUMBER = re.compile(r"0[xX][0-9a-fA-F]+[uU]?|(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?(?:[fFuU]|lf|LF)?")
# Every symbol is a character of plane 15 (private use, four bytes in UTF-8: _kgram_hashes slices bytes).
_STUDENT_NAME = "\U000FFFF0"  # the symbol of every name the student chose
_FILE_SEAM = "\U000FFFF1"  # between two files of one submission
ALPHABET_START = 0xF0000


def import_detector() -> None:
    """Import copydetect and the lexer beforehand (a batch does it in a thread while its workers
    grade, beside the plotting library): copydetect's package imports matplotlib's pyplot,
    jinja2 and tqdm, 0.1-0.2 s after matplotlib itself, 1.5 s without it, otherwise paid at
    the end of the command.  Quietly: a missing copydetect is said by class_similarity."""
    try:
        import copydetect.utils  # noqa: F401
        _lexer()
    except Exception:
        pass


def _lexer():
    from pygments.lexers import get_lexer_by_name

    return get_lexer_by_name("glsl")


def _value(literal: str) -> str:
    """A number literal as its value: one spelling for every way of writing it."""
    text = literal.rstrip("fFuUlL")
    try:
        value = float(int(text, 16)) if text[:2].lower() == "0x" else float(text)
    except ValueError:
        return literal
    return repr(value)


@dataclass(frozen=True)
class Normalised:
    """A submission's normalised tokens, one character each, and where each came from."""
    text: str
    spans: tuple[tuple[int, int, int], ...]  # per character: (file index, start, end) in that file
    files: tuple[tuple[str, str], ...]  # (file name, text) as submitted


@lru_cache(maxsize=None)
def _category(kind) -> str:
    """What normalising makes of a token type: "preproc", "layout" (comments and white space),
    "name", "number" or "other".  Pygments' ``kind in token.Name`` walks up the type's
    parents in Python: worked out once per type (a lexer has a few dozen) rather than for
    every token, which takes a sixth off a class's similarity time."""
    from pygments import token

    if kind in token.Comment.Preproc:
        return "preproc"
    if kind in token.Comment or kind in token.Text:
        return "layout"
    if kind in token.Name:
        return "name"
    if kind in token.Number:
        return "number"
    return "other"


def _tokens(text: str):
    """(start, end, token type, value) of the code's tokens, a literal split by the lexer made whole."""
    out = []
    skip_to = 0
    for start, kind, value in _lexer().get_tokens_unprocessed(text):
        end = start + len(value)
        if end <= skip_to:
            continue
        if _category(kind) == "number":
            m = _NUMBER.match(text, start)
            if m:
                out.append((start, m.end(), kind, m.group()))
                skip_to = m.end()
                continue
        out.append((start, end, kind, value))
    return out


def fixed_names(texts: Iterable[str]) -> frozenset[str]:
    """The names of ``texts`` (the lab's starter and reference shaders) that no student can
    rename: the functions they call without defining (GLSL's built-ins), the names after a
    dot (struct fields, swizzles) and the uniforms.  The references' own locals and
    functions are not among them: a student may call theirs anything."""
    from pygments import token

    called, defined, fixed = set(), set(), set()
    for text in texts:
        code = [t for t in _tokens(text) if not (t[2] in token.Comment or t[2] in token.Text)]
        for i, (_, _, kind, value) in enumerate(code):
            if kind not in token.Name:
                continue
            before = code[i - 1] if i else None
            after = code[i + 1] if i + 1 < len(code) else None
            if after is not None and after[3] == "(":
                # `vec3 shade(` defines shade; `normalize(` calls it
                is_type = before is not None and (before[2] in token.Keyword.Type or before[2] in token.Name)
                (defined if is_type else called).add(value)
            if before is not None and before[3] == ".":
                fixed.add(value)
            if i >= 2 and code[i - 2][3] == "uniform":
                fixed.add(value)
    return frozenset(fixed | (called - defined))


def normalise(files: Sequence[tuple[str, str]], fixed: frozenset[str], alphabet: dict[str, str]) -> Normalised:
    """``files`` as one string of token symbols; ``alphabet`` (shared by the class, grown here)
    gives each distinct normalised token its character."""
    chars, spans = [], []
    for i, (_, text) in enumerate(files):
        if i:
            chars.append(_FILE_SEAM)
            spans.append((i, 0, 0))
        for start, end, kind, value in _tokens(text[:MAX_FILE_CHARS]):
            category = _category(kind)
            if category == "preproc":
                word = "#" + " ".join(value.split())  # `#version 330 core`, whatever its spacing
            elif category == "layout":
                continue  # comments and layout
            elif category == "name":
                word = value if value in fixed else _STUDENT_NAME
            elif category == "number":
                word = _value(value)
            else:
                word = value
            if word not in alphabet:
                alphabet[word] = chr(ALPHABET_START + min(len(alphabet), 0xFFEF))  # past 65,519 words: one
            chars.append(alphabet[word])
            spans.append((i, start, end))
    return Normalised("".join(chars), tuple(spans), tuple(files))


@dataclass(frozen=True)
class _Prints:
    """One submission's winnowed fingerprints: their hashes, where each is (token positions), and
    how many tokens they cover (what a share is a share of)."""
    hashes: frozenset
    index: Mapping[int, list[int]]
    coverage: int


def _kgram_hashes(text: str):
    """The hash of every K-token k-gram.  Not Python's hash(), which copydetect's own k-grams
    use: it is salted per process, and an export would then list other pairs each time it ran."""
    import numpy as np

    data = text.encode("utf-8")  # private-use characters: 4 bytes each, so k-grams are byte slices
    width = 4
    return np.array([int.from_bytes(hashlib.blake2b(data[i * width:(i + K) * width], digest_size=8).digest(),
                                    "little", signed=True) for i in range(len(text) - K + 1)], dtype=np.int64)


def _fingerprint(doc: Normalised, boilerplate: frozenset = frozenset()) -> _Prints:
    from copydetect.utils import get_token_coverage, winnow

    hashes = _kgram_hashes(doc.text)
    if not len(hashes):
        return _Prints(frozenset(), {}, 0)
    selected, positions = winnow(hashes, WINDOW, remove_duplicates=False)
    index: dict[int, list[int]] = {}
    for h, i in zip(selected.tolist(), positions.tolist()):
        if h not in boilerplate:
            index.setdefault(h, []).append(i)
    return _Prints(frozenset(index), index, int(get_token_coverage(index, K, len(doc.text))))


def _overlap(a: _Prints, b: _Prints):
    """copydetect's comparison of two fingerprint sets: each one's share of its covered tokens
    that the other has too, and the shared slices (token positions) of each."""
    import numpy as np
    from copydetect.utils import find_fingerprint_overlap, get_copied_slices

    idx_a, idx_b = find_fingerprint_overlap(set(a.hashes), set(b.hashes), a.index, b.index)
    slices_a, slices_b = get_copied_slices(idx_a, K), get_copied_slices(idx_b, K)
    share_a = float(np.sum(slices_a[1] - slices_a[0])) / a.coverage if a.coverage else 0.0
    share_b = float(np.sum(slices_b[1] - slices_b[0])) / b.coverage if b.coverage else 0.0
    return share_a, share_b, slices_a, slices_b


def _regions(doc: Normalised, slices) -> tuple[SharedRegion, ...]:
    """copydetect's shared slices (token positions) as character ranges of the files as submitted."""
    out: list[SharedRegion] = []
    for start, end in zip(*(list(map(int, s)) for s in slices)):
        by_file: dict[int, list[tuple[int, int]]] = {}
        for f, a, b in doc.spans[start:end]:
            if b > a:
                by_file.setdefault(f, []).append((a, b))
        for f, ranges in by_file.items():
            out.append(SharedRegion(doc.files[f][0], ranges[0][0], ranges[-1][1]))
    return tuple(out)


def listed(share_a: float, share_b: float, threshold: float = THRESHOLD, threshold_one: float = THRESHOLD_ONE) -> bool:
    return min(share_a, share_b) >= threshold or max(share_a, share_b) >= threshold_one


def similar_pairs(submissions: Mapping[str, Sequence[tuple[str, str]]], starter: Sequence[tuple[str, str]] = (),
                  fixed: frozenset[str] = frozenset(), threshold: float = THRESHOLD,
                  threshold_one: float = THRESHOLD_ONE) -> list[SimilarPair]:
    """Every pair of ``submissions`` (student -> its (file name, text)s, in the lab's file order)
    that ``listed`` says is similar, the most similar first.  ``starter``: the lab's starter
    files, left out; ``fixed``: the names kept (``fixed_names``)."""
    alphabet: dict[str, str] = {}
    docs = {s: normalise(files, fixed, alphabet) for s, files in submissions.items()}
    first = {s: _fingerprint(d) for s, d in docs.items()}
    held = Counter(h for f in first.values() for h in f.hashes)
    boilerplate = {h for h, n in held.items() if n > max(COMMON_AT_LEAST, COMMON_SHARE * len(docs))}
    if starter:
        boilerplate |= _fingerprint(normalise(starter, fixed, alphabet)).hashes
    prints = {s: _fingerprint(d, frozenset(boilerplate)) for s, d in docs.items()}
    students = sorted(prints)
    pairs = []
    for i, a in enumerate(students):
        for b in students[i + 1:]:
            fa, fb = prints[a], prints[b]
            if not fa.hashes & fb.hashes:
                continue
            share_a, share_b, slices_a, slices_b = _overlap(fa, fb)
            if not listed(share_a, share_b, threshold, threshold_one):
                continue
            pairs.append(SimilarPair(
                SimilarSide(a, float(share_a), docs[a].files, _regions(docs[a], slices_a)),
                SimilarSide(b, float(share_b), docs[b].files, _regions(docs[b], slices_b))))
    return sorted(pairs, key=lambda p: (-(p.a.shared + p.b.shared), p.a.student, p.b.student))


def lab_files_of(folder: Path, lab_files: Sequence[str]) -> list[tuple[str, str]]:
    """The lab's files of one student's safe copy (DIR/work/<student>), where the intake found
    them (the shallowest folder holding most of them); unreadable or missing files are left out."""
    from .unpack import _find_root

    if not folder.is_dir():
        return []
    root, _ = _find_root(folder, lab_files, [])
    out = []
    for name in lab_files:
        path = root / name
        try:
            if path.is_file() and not path.is_symlink() and path.stat().st_size <= MAX_FILE_CHARS:
                out.append((name, path.read_bytes().decode("utf-8", "replace")))
        except OSError:
            continue
    return out


def class_similarity(work: Path, students: Iterable[str], lab) -> Optional[list[SimilarPair]]:
    """The similar pairs of the students' safe copies under ``work`` for ``lab`` (a LabSpec);
    None when copydetect is not installed (the ``teacher`` extra)."""
    import importlib.util

    if importlib.util.find_spec("copydetect") is None:  # found, not imported: importing it takes pyplot
        return None
    from ..io.shaders import reference_texts

    students = list(students)
    if len(students) < 2:
        return []

    starter = lab_files_of(lab.root / "starter", lab.files)
    references = list(reference_texts().values())
    colour = Path(lab.root).parent.parent / "reference_shaders" / "colour" / "colour.glsl"
    if lab.kind == "colour" and colour.is_file():
        references.append(colour.read_text(encoding="utf-8"))
    fixed = fixed_names([t for _, t in starter] + references)
    submissions = {s: files for s in students if (files := lab_files_of(work / s, lab.files))}
    return similar_pairs(submissions, starter, fixed)
