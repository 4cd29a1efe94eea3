"""Strings that reach LAMMPS: quoted, checked or refused, so that none is read as a command.

LAMMPS's input parser (src/input.cpp, ``Input::file``, ``parse``, ``nextword``,
``substitute``; ``lammps_commands_string`` in src/library.cpp) reads a line like this:

* lines end at ``\\n``; a line whose last character (after trailing blanks) is ``&``
  continues on the next one, and an odd number of ``\"\"\"`` on a line joins the following
  lines up to the closing ``\"\"\"``; a comment line is no exception;
* ``#`` starts a comment, except inside ``'...'``, ``"..."`` or ``\"\"\"...\"\"\"``;
* every non-ASCII character of the line is replaced by an ASCII look-alike or dropped
  (``utils::utf8_subst``), quoted or not;
* ``$x``, ``${name}`` and ``$(expr)`` are substituted, except inside quotes; the value of a
  variable is not scanned again: neither ``#`` nor ``$``, quotes or non-ASCII characters in
  it mean anything;
* words are split at blanks (space, tab, newline, vertical tab, form feed, carriage return),
  after substitution; a word that starts with a quote ends at the matching quote, which must
  be followed by a blank or the end of the line.

Paths in commands that LAMMPS then opens have two more meanings: ``*`` in the name of a dump
or a restart file is replaced by the timestep (one file per step, or the newest of several
for ``read_restart``), and ``%`` by the processor (one file per rank).

Hence the output folder reaches the input as the value of the variable ``out``
(``-var out PATH``, used as ``${out}/FILE``): any character works there except blanks and
control characters (the words split) and ``*`` and ``%``. :func:`output_folder_value`
checks that; the templates and the driver's own commands name the folder only as ``${out}``.
A literal string in a command goes through :func:`lammps_quote`; non-ASCII
text cannot be quoted (the parser rewrites it first). A string in a comment goes through
:func:`comment_text`.
"""

from __future__ import annotations

import json
import os
import unicodedata
from pathlib import Path

from .errors import OutputPathError, UnsafeTextError

#: the characters at which LAMMPS splits words (nextword(): " \t\n\v\f\r")
BLANKS = " \t\n\v\f\r"
TRIPLE = '"""'
_BLANK_NAMES = {
    " ": "a space",
    "\t": "a tab",
    "\n": "a line break",
    "\r": "a carriage return",
    "\v": "a vertical tab",
    "\f": "a form feed",
}


def _has_control(text: str) -> bool:
    return any(unicodedata.category(ch) == "Cc" for ch in text)


def _is_utf8(text: str) -> bool:
    """False for a str holding surrogate escapes (bytes of a file name that are not UTF-8)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _is_plain_word(text: str) -> bool:
    """A word LAMMPS reads back unchanged without quotes."""
    return (
        text != ""
        and text.isascii()
        and not _has_control(text)
        and not any(ch in text for ch in BLANKS + "#$'\"")
        and not text.endswith("&")
    )


def lammps_quote(text: str) -> str:
    """``text`` as one word of a LAMMPS command: unchanged when it needs no quotes, else in
    the quotes that keep it literal (``"..."``, ``'...'`` or ``\"\"\"...\"\"\"``).

    Raises UnsafeTextError for what no quoting keeps: an empty string, non-ASCII characters
    (LAMMPS rewrites them before it looks at quotes), control characters (line breaks), and
    text that holds every kind of quote in a way none of them can enclose.
    """
    if not isinstance(text, str) or text == "":
        raise UnsafeTextError(f"{text!r}: an empty string cannot be a LAMMPS word")
    if not text.isascii():
        raise UnsafeTextError(
            f"{text!r}: LAMMPS replaces or drops non-ASCII characters in "
            "commands, quoted or not; use ASCII characters only"
        )
    if _has_control(text):
        raise UnsafeTextError(
            f"{text!r}: control characters (line breaks, tabs) cannot be quoted for LAMMPS"
        )
    if _is_plain_word(text):
        return text
    if '"' not in text:
        return f'"{text}"'
    if "'" not in text:
        return f"'{text}'"
    # triple quotes end at the first """ after the opening one: the text must neither hold
    # """ nor end with " (that " and the closing """ would end it one character early)
    if TRIPLE not in text and not text.endswith('"'):
        return f"{TRIPLE}{text}{TRIPLE}"
    raise UnsafeTextError(
        f'{text!r}: holds both quote characters and """ (or ends with '
        '"): no LAMMPS quoting keeps it in one word'
    )


def comment_text(text: str) -> str:
    """``text`` for a ``#`` comment of a LAMMPS input file: unchanged when it is safe there,
    else as a JSON string (escaped line breaks and quotes, so it neither ends the comment
    line, nor continues it with a final ``&``, nor opens a ``\"\"\"`` block)."""
    if (
        not _has_control(text)
        and TRIPLE not in text
        and not text.rstrip().endswith("&")
        and _is_utf8(text)
    ):
        return text
    return json.dumps(text, ensure_ascii=True)


def shown(path: str | bytes | os.PathLike) -> str:
    """A path for a one-line message: control characters and undecodable bytes escaped."""
    text = os.fspath(path)
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if _has_control(text) or any("\udc80" <= ch <= "\udcff" for ch in text):
        return ascii(text)[1:-1]
    return text


def output_folder_value(out: str | os.PathLike) -> str:
    """The absolute output folder as LAMMPS gets it (``-var out``), or OutputPathError.

    The path is resolved as the run resolves it (symbolic links followed), and refused when
    LAMMPS would split it into words (blanks, control characters), read it as several files
    (``*``, ``%``), or when it is not valid UTF-8 (the lammps module encodes its arguments
    so)."""
    given = os.fspath(out)
    try:
        text = str(Path(out).resolve())
    except (OSError, RuntimeError, ValueError) as err:
        raise OutputPathError(f"output folder '{shown(given)}' cannot be resolved: {err}") from None
    label = f"'{shown(given)}'" + ("" if text == given else f" (resolved: '{shown(text)}')")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise OutputPathError(
            f"output folder {label} is not valid UTF-8: LAMMPS takes file "
            "names as UTF-8 text; rename it"
        ) from None
    bad = sorted({ch for ch in text if ch in BLANKS or unicodedata.category(ch) == "Cc"})
    if bad:
        names = ", ".join(_BLANK_NAMES.get(ch, f"control character U+{ord(ch):04X}") for ch in bad)
        raise OutputPathError(
            f"output folder {label} holds {names}: LAMMPS splits file names "
            "there; choose a folder without blanks or control characters"
        )
    wild = sorted({ch for ch in text if ch in "*%"})
    if wild:
        raise OutputPathError(
            f"output folder {label} holds {' and '.join(wild)}: LAMMPS reads "
            "'*' in a dump or restart file name as the timestep and '%' as "
            "the processor; choose a folder without them"
        )
    return text
