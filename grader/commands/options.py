"""Options that several commands share, written once (each command may say its own help)."""
from __future__ import annotations

import click

INTERFACE_HELP = "the interface profile the shaders are written to (default: the lab's; see glgrade interface)"


def interface_option(help: str = INTERFACE_HELP):
    """``--interface NAME|FILE``: the profile the students' shaders are graded through
    (``io/labs.find_lab(lab, interface)``)."""
    return click.option("--interface", "interface", metavar="NAME|FILE", default=None, help=help)
