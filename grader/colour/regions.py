"""Where on its inputs a colour function is wrong, and in which outputs: pure NumPy.

A failing check whose values no catalogue mistake explains names nothing; it
says what is wrong instead.  The worst sample alone ("(0, 1, 0.5) gives ...
instead of ...") leaves the student to guess the rest, so this module also
says which output channels are off and by how much, and whether the wrong
samples lie in one named region of the input domain: a hue sector, the
greys, the lighter half, one side of the sRGB knee.  A region is named only
when it is true of the samples: it holds every wrong one ("all at hues from
green to cyan"), or none of many ("right on the greys").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.message import N_, Message, joined, say
from . import expected as exp_mod
from .compare import pair_errors
from .grid import FUNCTION_DOMAIN

# The sRGB curves' knees: where the linear segment meets the power (IEC 61966-2-1).
KNEE = {"srgb_to_linear": 0.04045, "linear_to_srgb": 0.0031308}
# A region said to be right must hold at least this many grid points: "right at black" is a
# single sample and tells the student nothing.
MIN_RIGHT = 16
_HUES = tuple(say(h) for h in (N_("red"), N_("yellow"), N_("green"), N_("cyan"), N_("blue"), N_("magenta")))


@dataclass(frozen=True)
class Region:
    """A named set of a grid's samples."""

    words: Message  # "inputs whose hue lies between green and cyan (120-180 degrees)"
    members: np.ndarray  # (N,) bool


def _hue_degrees(rgb: np.ndarray) -> np.ndarray:
    """The hue of each RGB sample in [0, 360) (NaN for greys): the lab's own expected rgb_to_hls
    (colorsys, disk-cached for the grid), not a second hue formula."""
    x = np.asarray(rgb).reshape(-1, 3)
    chroma = x.max(axis=1).astype(np.float64) - x.min(axis=1)
    return np.where(chroma > 0.0, exp_mod.expected("rgb_to_hls", x)[:, 0], np.nan)


def _sectors(hue: np.ndarray, what) -> list[Region]:
    """The six 60-degree hue sectors and the arcs of two and three of them (a wrong branch of a
    sextant formula covers one or two sectors; a wrong formula for one channel, three)."""
    # Closed arcs: a hue on a boundary (magenta, 300) is in the sectors on both sides of it,
    # as a formula's branches may take it either way.
    known = np.isfinite(hue)
    out = []
    for span in (1, 2, 3):
        for k in range(6):
            end = (k + span) % 6
            members = known & (np.mod(np.nan_to_num(hue) - 60.0 * k, 360.0) <= 60.0 * span)
            out.append(Region(say("{what} between {a} and {b} ({lo}-{hi} degrees)", what=what, a=_HUES[k],
                                  b=_HUES[end], lo=60 * k, hi=60 * (k + span)), members))
    return out


def regions_for(function: str, inputs: np.ndarray) -> list[Region]:
    """The named regions of ``function``'s input domain, on the samples ``inputs``."""
    x = np.asarray(inputs, dtype=np.float64).reshape(-1, 3)
    domain = FUNCTION_DOMAIN[function]
    if domain == "rgb":
        mx, mn = x.max(axis=1), x.min(axis=1)
        lightness = (mx + mn) / 2.0
        return [Region(say("black"), mx == 0.0), Region(say("white"), mn == 1.0),
                Region(say("the greys (R = G = B)"), mx == mn),
                *_sectors(_hue_degrees(inputs), say("the colours whose hue lies")),
                Region(say("the lighter colours (lightness above 0.5)"), lightness > 0.5),
                Region(say("the darker colours (lightness at most 0.5)"), lightness <= 0.5)]
    if domain == "hls":
        h, lightness, s = x[:, 0], x[:, 1], x[:, 2]
        return [Region(say("the inputs with a hue outside [0, 360)"), (h < 0.0) | (h >= 360.0)),
                Region(say("the inputs with a hue within [0, 360)"), (h >= 0.0) & (h < 360.0)),
                *_sectors(np.mod(h, 360.0), say("the inputs whose hue lies")),
                Region(say("the inputs with S = 0 (greys)"), s == 0.0),
                Region(say("the inputs with L above 0.5"), lightness > 0.5),
                Region(say("the inputs with L at most 0.5"), lightness <= 0.5)]
    if domain == "channel":
        knee = KNEE[function]
        return [Region(say("the inputs with every channel at most {knee:g} (the linear segment)", knee=knee),
                       np.all(x <= knee, axis=1)),
                Region(say("the inputs with a channel above {knee:g} (the power segment)", knee=knee),
                       np.any(x > knee, axis=1)),
                Region(say("0 and 1"), np.all((x == 0.0) | (x == 1.0), axis=1))]
    return [Region(say("black (X = Y = Z = 0)"), x.sum(axis=1) == 0.0)]  # xyz


def where_wrong(function: str, inputs: np.ndarray, bad: np.ndarray) -> Message | None:
    """A clause on where the wrong samples (``bad``, (N,) bool) are, or None when no region says it.

    The smallest region holding every wrong sample, if it is not the whole grid; else the
    largest region (of at least MIN_RIGHT samples) holding none.
    """
    bad = np.asarray(bad, dtype=bool)
    if not bad.any():
        return None
    regions = [r for r in regions_for(function, inputs) if r.members.any()]
    holding = [r for r in regions if not (bad & ~r.members).any() and not r.members.all()]
    if holding:
        r = min(holding, key=lambda r: int(r.members.sum()))
        k, m = int(bad.sum()), int(r.members.sum())
        share = say("every one of them") if k == m else say("{k} of its {m} grid points", k=k, m=m)
        return say("all the wrong values are at {region}: {share}", region=r.words, share=share)
    right = [r for r in regions if not (bad & r.members).any() and int(r.members.sum()) >= MIN_RIGHT]
    if right:
        r = max(right, key=lambda r: int(r.members.sum()))
        return say("the values at {region} are right ({n} grid points)", region=r.words, n=int(r.members.sum()))
    return None


def channel_errors(function: str, outputs: np.ndarray, reference: np.ndarray, graded: np.ndarray) -> dict[str, float]:
    """The largest error of each output channel (hues in degrees), over the graded samples where
    both are finite: {"C": 0.5, "M": 0.0, ...}."""
    out = {}
    for c, name in enumerate(exp_mod.CHANNELS[function]):
        only = np.zeros_like(graded)
        only[:, c] = graded[:, c]
        e = pair_errors(function, outputs, reference, only)
        e = e[np.isfinite(e)]
        worst = float(e.max()) if e.size else 0.0
        out[name] = worst * 360.0 if exp_mod.HUE_CHANNEL.get(function) == c else worst
    return out


def channels_clause(function: str, errors: dict[str, float], pixel: float) -> Message | None:
    """"only M is off (by up to 0.5); C and Y are right", or None for a one-channel output."""
    if len(errors) < 2:
        return None
    hue = exp_mod.HUE_CHANNEL.get(function)
    names = list(errors)

    def off(name: str) -> bool:
        limit = pixel * 360.0 if hue is not None and names.index(name) == hue else pixel
        return errors[name] > limit

    wrong = [n for n in names if off(n)]
    if not wrong:
        return None
    parts = [say("{channel} by up to {error:.3g} degrees", channel=n, error=errors[n])
             if hue is not None and names.index(n) == hue else say("{channel} by up to {error:.3g}", channel=n,
                                                                   error=errors[n])
             for n in wrong]
    right = [n for n in names if not off(n)]
    text = say("off: {parts}", parts=joined(parts, ", "))
    if right:
        text = say("{text}; {channels} is right", text=text, channels=right[0]) if len(right) == 1 else \
            say("{text}; {channels} are right", text=text, channels=_and(right))
    return text


def _and(words: list[str]) -> Message:
    return say("{some} and {last}", some=", ".join(words[:-1]), last=words[-1])
