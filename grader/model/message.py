"""A sentence a student reads, kept as its message id (the English template) and parameters.

Grading writes what it found in English, but a report may speak another language.  So
that the grading floors need no language, each student-facing sentence is a ``Message``:
its ``id`` is the English template (``"{what} differs from the reference by {err}"``),
its ``params`` the values put into it.  The report floor translates the id through gettext
and formats the parameters in the report's language (a decimal comma in Czech); the
English text (``english``) is what the same formatting gives untranslated, so a result
still carries its English sentence for readers that know nothing of messages.

A parameter is a number (formatted by the template's spec, then in the language's
digits), a string said verbatim (a GLSL identifier, a file name, a driver's log), or a
Message itself (a phrase translated on its own).  A message with ``parts`` is its parts
said one after another, joined by ``sep`` (sentences, a list of phrases; itself translated).  A message with
a ``plural`` template picks singular or plural (in a language with more forms, its own)
by the parameter ``n``.  ``{what!u}`` says a parameter capitalised, where it begins a sentence.

Babel finds the templates where they are written: ``say(template, ...)`` and
``sayn(singular, plural, n, ...)`` are its keywords, with ``N_`` for a template defined apart from
its use (a separator with a word in it, ``joined(names, N_(" and no "))``) (babel.cfg).  The model stays pure: no
gettext here, only the English rendering and the JSON form.
"""
from __future__ import annotations

import math
import string
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Any, Callable, Mapping, Optional


def _freeze(value: Any) -> Any:
    if isinstance(value, Message):
        return value
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    if isinstance(value, bool):
        return value
    if hasattr(value, "item") and not isinstance(value, (int, float, str)):  # NumPy scalar
        value = value.item()
    if isinstance(value, (int, float, str)) or value is None:
        return value
    raise TypeError(f"a message cannot hold {type(value).__name__} {value!r}")


@dataclass(frozen=True)
class Message:
    id: str = ""  # the English template; "" for a message made of parts
    params: Mapping[str, Any] = field(default_factory=dict)
    plural: str = ""  # the English plural template, chosen by params["n"]
    parts: tuple["Message", ...] = ()
    sep: str = " "

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", MappingProxyType({str(k): _freeze(v) for k, v in self.params.items()}))
        object.__setattr__(self, "parts", tuple(self.parts))

    def __hash__(self) -> int:
        return hash((self.id, tuple(sorted(self.params.items())), self.plural, self.parts, self.sep))

    @cached_property
    def english(self) -> str:
        # Kept once said: a message is frozen, parameters and parts included, so its English
        # never changes, and every result made of it (a replace, a decoded copy) asks for it
        # again to check its text (split); a batch of 32 rendered about 1 400 of them twice.
        return render(self, ENGLISH)

    def __str__(self) -> str:
        return self.english

    # -- the JSON form (model/result.py's codec) ---------------------------------
    def to_dict(self) -> dict[str, Any]:
        if self.parts:
            return {"parts": [p.to_dict() for p in self.parts], "sep": self.sep}
        out: dict[str, Any] = {"id": self.id, "params": {k: _param_to_json(v) for k, v in self.params.items()}}
        if self.plural:
            out["plural"] = self.plural
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Message":
        if "parts" in d:
            return cls(parts=tuple(cls.from_dict(p) for p in d["parts"]), sep=str(d.get("sep", " ")))
        return cls(str(d["id"]), {str(k): _param_from_json(v) for k, v in (d.get("params") or {}).items()},
                   plural=str(d.get("plural", "")))


def _param_to_json(v: Any) -> Any:
    if isinstance(v, Message):
        return {"message": v.to_dict()}
    if isinstance(v, tuple):
        return [_param_to_json(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):  # strict JSON has no token for them
        return {"number": "nan" if v != v else ("inf" if v > 0 else "-inf")}
    return v


def _param_from_json(v: Any) -> Any:
    if isinstance(v, dict) and "message" in v:
        return Message.from_dict(v["message"])
    if isinstance(v, dict) and "number" in v:
        return float(v["number"])
    if isinstance(v, list):
        return tuple(_param_from_json(x) for x in v)
    return v


# A phrase that says nothing (an optional clause left out); not ``say("")``, which gettext
# would answer with the catalogue's header.
NOTHING = Message()


def say(template: str, **params: Any) -> Message:
    """A sentence or phrase a student reads: ``template`` is its id, in English."""
    return Message(template, params)


def sayn(singular: str, plural: str, n: int, **params: Any) -> Message:
    """One of two forms by the count ``n`` (a parameter of both)."""
    return Message(singular, {**params, "n": n}, plural=plural)


def joined(parts, sep: str = " ") -> Message:
    """``parts`` (messages or verbatim strings) said one after another."""
    return Message(parts=tuple(p if isinstance(p, Message) else verbatim(str(p)) for p in parts), sep=sep)


def literal(text: str) -> Message:
    """A sentence written as data (a catalogue's mistake), its own id: translated where the
    catalogue has it (its braces are the text's, not parameters)."""
    return Message(text.replace("{", "{{").replace("}", "}}"))


def verbatim(text: str) -> Message:
    """Text said as it is in every language (a driver's log, a code line)."""
    return Message("{text}", {"text": text})


def N_(template: str) -> str:
    """A template marked for the catalogue where it is defined, made a message (``say``) where
    it is used."""
    return template


def english(value: Any) -> str:
    """A Message's English text, or a string as it is."""
    return value.english if isinstance(value, Message) else str(value)


@dataclass(frozen=True)
class Speech:
    """How a language says a message: its templates and its digits."""

    gettext: Callable[[str], str]
    ngettext: Callable[[str, str, int], str]
    decimal: str = "."
    group: str = ","


ENGLISH = Speech(lambda s: s, lambda s, p, n: s if n == 1 else p)


class _Formatter(string.Formatter):
    def __init__(self, speech: Speech):
        self.speech = speech

    def convert_field(self, value: Any, conversion: Optional[str]) -> Any:
        # ``{what!u}``: the phrase begins a sentence (str.capitalize, as the English always had it)
        if conversion == "u":
            return self.format_field(value, "").capitalize()
        return super().convert_field(value, conversion)

    def format_field(self, value: Any, format_spec: str) -> str:
        if isinstance(value, Message):
            return render(value, self.speech)
        if isinstance(value, tuple):
            return ", ".join(self.format_field(v, format_spec) for v in value)
        text = format(value, format_spec)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and (
                self.speech.decimal != "." or self.speech.group != ","):
            text = "".join(self.speech.decimal if ch == "." else self.speech.group if ch == "," else ch
                           for ch in text)
        return text


def render(message: Message, speech: Optional[Speech] = None) -> str:
    """``message`` in the language ``speech`` speaks (English by default)."""
    speech = speech or ENGLISH
    if message.parts:  # a separator with a word in it (" and no ") is translated too
        sep = speech.gettext(message.sep) if any(c.isalpha() for c in message.sep) else message.sep
        return sep.join(render(p, speech) for p in message.parts)
    if message.plural:
        template = speech.ngettext(message.id, message.plural, int(message.params.get("n", 0)))
    else:
        template = speech.gettext(message.id) if message.id else ""
    return _Formatter(speech).vformat(template, (), dict(message.params))


def split(value: Any, text: Optional[Message] = None) -> tuple[str, Optional[Message]]:
    """A result's (English text, message) from what a grader passed: a Message, or a plain
    string (said as it is: a driver's log, or a sentence nobody translated)."""
    if isinstance(value, Message):
        return value.english, value
    value = "" if value is None else str(value)
    # A text is kept only while it still says the English beside it: a result remade with a new
    # sentence (dataclasses.replace) would otherwise be translated from the old one.
    return value, (text if text is not None and text.english == value else None)


def text_to_json(m: Optional[Message]) -> Optional[dict[str, Any]]:
    return None if m is None else m.to_dict()


def text_from_json(d: Optional[Mapping[str, Any]]) -> Optional[Message]:
    return None if not d else Message.from_dict(d)
