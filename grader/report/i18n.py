"""The language a student reads the report in: gettext catalogues, English the default.

The reporters' own words are marked with ``_()`` (and ``ngettext``); Babel extracts them
(``pybabel extract -F babel.cfg -o grader/locale/glgrade.pot grader``) into
``grader/locale/<lang>/LC_MESSAGES/glgrade.po``, and a catalogue is compiled by Babel
when a report first speaks its language (no compiled file to fall out of date).  A word
a catalogue lacks is said in English: English is the fallback as well as the default.

Numbers follow the language: the decimal separator is the locale's (Babel's CLDR data),
so a Czech report reads ``2,5/3`` and ``12,0/255``.  Only what is printed while a report
speaks (``speaking``) is translated; what is stored (JSON, CSV, the database) never is.

Which language (``resolve``): ``--lang``, else the lab's ``[feedback] language``, else the
locale (``LANGUAGE``, ``LC_ALL``, ``LC_MESSAGES``, ``LANG``), else English; a language
without a catalogue is English.

The sentences grading wrote (a check's message, a finding, a mistake's description, a
verdict, a repair's change, a note) are stored as messages (grader/model/message.py: the
English template as the id, with its parameters); ``said`` says one in the report's
language, through the same catalogue (Babel's keywords ``say`` and ``sayn:1,2``).  In
English it returns the stored English text itself, so English reports are what they were.
"""
from __future__ import annotations

import contextvars
import gettext
import io
import os
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator, Mapping, Optional

from ..model.message import Message, Speech, render

LOCALE_DIR = Path(__file__).resolve().parents[1] / "locale"
DOMAIN = "glgrade"
DEFAULT = "en"
LOCALE_VARIABLES = ("LANGUAGE", "LC_ALL", "LC_MESSAGES", "LANG")


@dataclass(frozen=True)
class Language:
    code: str
    translations: gettext.NullTranslations
    decimal: str  # the decimal separator
    group: str = ","  # the thousands separator

    @property
    def speech(self) -> Speech:
        return Speech(self.translations.gettext, self.translations.ngettext, self.decimal, self.group)

    def number(self, text: str) -> str:
        """A number as formatted in English (``2.5``, ``12.0/255``) in this language's digits."""
        return text if self.decimal == "." else text.replace(".", self.decimal)


_ENGLISH = Language(DEFAULT, gettext.NullTranslations(), ".")
_current: contextvars.ContextVar[Language] = contextvars.ContextVar("glgrade_language", default=_ENGLISH)


def catalogue_path(code: str) -> Path:
    return LOCALE_DIR / code / "LC_MESSAGES" / f"{DOMAIN}.po"


def available() -> tuple[str, ...]:
    """The languages with a catalogue, English first."""
    found = sorted(p.parent.parent.name for p in LOCALE_DIR.glob(f"*/LC_MESSAGES/{DOMAIN}.po"))
    return (DEFAULT, *[c for c in found if c != DEFAULT])


@lru_cache(maxsize=None)
def language(code: str) -> Language:
    """The language ``code`` (``cs``, ``cs_CZ``): its catalogue compiled, its decimal separator;
    English for ``en`` or a language without a catalogue."""
    code = _base(code)
    path = catalogue_path(code)
    if code == DEFAULT or not path.is_file():
        return _ENGLISH
    from babel.messages.mofile import write_mo
    from babel.messages.pofile import read_po
    from babel.numbers import get_decimal_symbol, get_group_symbol

    with path.open("rb") as f:
        catalog = read_po(f, locale=code)
    buf = io.BytesIO()
    write_mo(buf, catalog, use_fuzzy=False)  # a fuzzy translation is a guess: English instead
    buf.seek(0)
    return Language(code, gettext.GNUTranslations(buf), get_decimal_symbol(code), get_group_symbol(code))


def _base(code: str) -> str:
    """``cs_CZ.UTF-8`` -> ``cs``."""
    return code.split(".")[0].split("@")[0].replace("-", "_").split("_")[0].lower()


def from_locale(environ: Optional[Mapping[str, str]] = None) -> Optional[str]:
    """The first language of the locale variables that has a catalogue (gettext's order), or None."""
    environ = os.environ if environ is None else environ
    have = set(available())
    for name in LOCALE_VARIABLES:
        value = environ.get(name)
        if not value:
            continue
        for part in value.split(":"):  # LANGUAGE may list several
            code = _base(part)
            if code in ("c", "posix"):
                return None
            if code in have:
                return code
        return None  # the first variable set decides, as gettext has it
    return None


def resolve(option: Optional[str], lab_language: Optional[str] = None,
            environ: Optional[Mapping[str, str]] = None) -> str:
    """``--lang``, else the lab's ``[feedback] language``, else the locale, else English."""
    for code in (option, lab_language):
        if code:
            return _base(code) if _base(code) in available() else DEFAULT
    return from_locale(environ) or DEFAULT


def current() -> Language:
    return _current.get()


@contextmanager
def speaking(code: str) -> Iterator[Language]:
    """Reports printed inside speak ``code``."""
    token = _current.set(language(code))
    try:
        yield _current.get()
    finally:
        _current.reset(token)


def _(message: str) -> str:
    return _current.get().translations.gettext(message)


def N_(message: str) -> str:
    """A word marked for the catalogue where it is defined, translated where it is said (``_``)."""
    return message


def ngettext(singular: str, plural: str, n: int) -> str:
    return _current.get().translations.ngettext(singular, plural, n)


def said(english: Any, text: Optional[Message] = None) -> str:
    """A sentence grading wrote, in the report's language: ``text`` (its message) translated,
    or ``english`` as stored where the report speaks English or the sentence has no message."""
    lang = _current.get()
    if isinstance(english, Message):
        english, text = english.english, english
    if text is None or lang.code == DEFAULT:
        return str(english)
    return render(text, lang.speech)


def said_of(item: Any) -> str:
    """``said`` for a finding, diagnosis, verdict or check result (its ``message`` and ``text``)."""
    return said(item.message, getattr(item, "text", None))


def said_change(repair: Any) -> str:
    return said(repair.change, repair.change_text)


def said_note(result: Any, note: str) -> str:
    """One of a result's ``skipped`` notes, in the report's language."""
    return said(note, result.skipped_text.get(note))
