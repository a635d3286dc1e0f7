"""One colour and line style per method, fixed by its name, the same in every report and figure.

Colours are Okabe and Ito's colour-blind-safe palette (2008), told apart under the common colour-vision deficiencies;
where two methods share a colour, their line styles differ. References are not methods: they are drawn as
horizontal lines in black and greys, never with a band, and the authors' curve in a style no method uses.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass

from benchmark.plugin.registry import REFERENCES as REFERENCE_NAMES

# Okabe-Ito, without its black (the references') and its yellow (too pale on white for a line).
VERMILLION, BLUE, ORANGE, SKY_BLUE, GREEN, PURPLE = "#D55E00", "#0072B2", "#E69F00", "#56B4E9", "#009E73", "#CC79A7"
PALETTE = (VERMILLION, BLUE, ORANGE, SKY_BLUE, GREEN, PURPLE)
LINE_STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v", "P")


@dataclass(frozen=True)
class Style:
    """How one method (or reference) is drawn: matplotlib colour, line style and marker."""

    color: str
    linestyle: str | tuple[float, tuple[float, float]]
    marker: str


# The built-in methods. The paper's pair (cbirl, and gaifo-paper, the paper's GAIfO) get the two most distinct
# colours; each family shares a colour and differs in line style, and colours that a deuteranope confuses
# (vermillion and orange, green and purple) never share one (tests/test_report.py).
BUILTIN = {
    "cbirl": Style(VERMILLION, "-", "o"),
    "nearest-progress": Style(VERMILLION, "--", "s"),
    "gaifo-paper": Style(BLUE, "-", "^"),
    "gaifo": Style(SKY_BLUE, "-", "D"),
    "gaifo-all": Style(SKY_BLUE, "--", "v"),
    "waifo": Style(BLUE, "--", "P"),
    "difo": Style(BLUE, ":", "o"),
    "bco": Style(GREEN, "-", "s"),
    "pwil": Style(PURPLE, "--", "^"),
    "density": Style(ORANGE, ":", "D"),
    "bc": Style(GREEN, "-.", "v"),  # privileged: expert actions
    "gail": Style(SKY_BLUE, "-.", "P"),  # privileged: expert actions
}
# References (REFERENCE_NAMES): the levels every score is read against.
REFERENCES = {
    "expert": Style("#000000", "--", ""),
    "rl": Style("#555555", "-.", ""),
    "random": Style("#999999", ":", ""),
}
# The authors' curve: black, thin, with crosses, and a hatched band: no method is drawn so.
AUTHORS = Style("#000000", "-", "x")


def base_name(label: str) -> str:
    """The registered name of a report's label: `cbirl[tau=0.5]` -> `cbirl`, marks (* †) dropped."""
    return re.split(r"[\[*†]", label, maxsplit=1)[0]


def is_reference(label: str) -> bool:
    return base_name(label) in REFERENCE_NAMES


def _digest(text: str) -> int:
    return int(hashlib.sha256(text.encode()).hexdigest(), 16)


def style(label: str) -> Style:
    """The style of a method or reference by its label, the same in every report: a built-in's own; a variant of
    one (`cbirl[tau=0.5]`) its colour with a line style and marker chosen by a hash of the label; a name not built
    in a colour and marker by a hash of its name, finely dotted, so that a plugin never takes a built-in's look."""
    name = base_name(label.rstrip("*†"))
    if name in REFERENCES:
        return REFERENCES[name]
    if name in BUILTIN:
        own = BUILTIN[name]
        if label.rstrip("*†") == name:
            return own
        digest = _digest(label.rstrip("*†"))
        return Style(own.color, LINE_STYLES[digest % len(LINE_STYLES)], MARKERS[digest // 4 % len(MARKERS)])
    digest = _digest(name)
    return Style(PALETTE[digest % len(PALETTE)], (0, (1, 1.5)), MARKERS[digest // len(PALETTE) % len(MARKERS)])
