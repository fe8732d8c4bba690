"""The grader's own error types (a student's mistakes are results, not exceptions)."""
from __future__ import annotations

from .message import Message


class GraderError(Exception):
    """Something the grader itself cannot do; the CLI turns it into exit code 2."""


class SceneError(GraderError):
    """A scene, lab or material file is invalid: names the file, the key and why."""

    def __init__(self, source: str | None, key: str, why: str):
        self.source, self.key, self.why = source, key, why
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{key}: {why}")


class LabError(SceneError):
    """A lab definition (lab.toml, catalogue) is invalid."""


class GLUnavailableError(GraderError):
    """No headless OpenGL context could be made; the message says what to install."""


class SubmissionError(GraderError):
    """The submission cannot be graded at all (missing folder or files)."""


class SubmissionFileError(SubmissionError):
    """One of the submission's files cannot be read as a shader; ``kind`` is its
    verdict kind (missing-file, file-too-large, bad-encoding), ``file`` its name."""

    def __init__(self, kind, file: str, message, line: int | None = None):
        # ``message``: a sentence (model/message.py) or plain text; ``text`` keeps the sentence for
        # the verdict, str() its English
        self.kind, self.file, self.line = kind, file, line
        self.text = message if isinstance(message, Message) else None
        super().__init__(str(message))


class MissingExtraError(GraderError):
    """A part of glgrade that a lean install leaves out: which package, which extra brings it."""

    def __init__(self, package: str, extra: str, what: str):
        self.package, self.extra = package, extra
        super().__init__(f"{what} needs {package}, which a plain `pip install glgrade` leaves out: "
                         f"pip install 'glgrade[{extra}]'")
