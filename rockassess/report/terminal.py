"""What reaches a terminal or a Markdown page from files and users: text, never markup.

Record titles, file names, CSV headers and scene block names are the user's (or an agency's)
text. On a terminal they are printed without rich markup or hyperlinks, with ANSI escapes
removed and other control characters shown as ``^X`` (as ``cat -v`` does), so that no name
can restyle, move or fake a line. In Markdown (report.md, the CI step summary) they are
escaped, so that no name can open a heading, split a table cell or inject HTML.
"""

from __future__ import annotations

import re

from rich.console import Console

#: ANSI escape sequences: CSI (colours, cursor moves), OSC (titles, hyperlinks), and the
#: two-character ones.
_ANSI = re.compile(r"\x1b(?:\[[0-?]*[ -/]*[@-~]|\][^\x07\x1b]*(?:\x07|\x1b\\)|[@-Z\\-_])")
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
_MARKDOWN = re.compile(r"([\\`*\[\]<>#|])")  # an intraword _ emphasises nothing


def clean(text) -> str:
    """Text safe to print: ANSI escapes removed, control characters (newlines too) as ``^X``,
    the bytes of a file name that is not UTF-8 as U+FFFD."""
    text = _ANSI.sub("", str(text).encode("utf-8", "surrogateescape").decode("utf-8", "replace"))
    return _CONTROL.sub(
        lambda m: (
            "^" + chr((ord(m.group()) + 64) % 128) if ord(m.group()) < 128 else f"<{ord(m.group()):02x}>"
        ),
        text,
    )


def md(text) -> str:
    """Text safe inside Markdown (a table cell, a heading, a list item): cleaned as for the
    terminal, then every character Markdown or HTML would act on backslash-escaped."""
    return _MARKDOWN.sub(r"\\\1", clean(text))


class SafeConsole(Console):
    """A rich Console that prints text as text: no markup, no emoji codes, no highlighting, and
    every string argument ``clean``-ed (tables clean their cells in ``render_table``)."""

    def __init__(self, **kwargs):
        kwargs.setdefault("markup", False)
        kwargs.setdefault("emoji", False)
        kwargs.setdefault("highlight", False)
        super().__init__(**kwargs)

    def print(self, *objects, **kwargs):
        kwargs.setdefault("markup", False)
        super().print(*(clean(o) if isinstance(o, str) else o for o in objects), **kwargs)


__all__ = ["SafeConsole", "clean", "md"]
