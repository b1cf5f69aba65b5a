"""Command-line parsing shared by sph1d's commands: a usage error is one ``sph1d: error:`` line.

argparse's own report of a usage error is the whole usage block and then
``PROG: error: MESSAGE``; every other error of the command line is one line
starting with ``sph1d:``, so scripts (and people) can read the last line of
stderr whatever went wrong. :class:`ArgumentParser` prints the message alone,
naming the ``--help`` that shows the usage, and exits with status 2 as
argparse does. :func:`printable` is how any text from outside (a file, an
argument) is printed.
"""

from __future__ import annotations

import argparse
from typing import NoReturn


def printable(text: object) -> str:
    """Text from a file or an argument (a title, an attribute) with control characters escaped.

    A result or case file, or an argument, can hold anything; printed raw, an escape sequence
    in it would reach the terminal. Tabs and newlines stay; every other line break (U+2028,
    U+2029 and the C0 and C1 ones) is escaped.
    """
    out = []
    for ch in str(text):
        code = ord(ch)
        if ch in "\n\t" or (
            code >= 0x20 and code != 0x7F and not 0x80 <= code < 0xA0 and ch not in "\u2028\u2029"
        ):
            out.append(ch)
        else:
            out.append(ch.encode("unicode_escape").decode("ascii"))
    return "".join(out)


def one_line(text: object) -> str:
    """:func:`printable` text on one line: its newlines and tabs made spaces."""
    return printable(text).replace("\n", " ").replace("\t", " ")


class ArgumentParser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose usage errors are one line: ``sph1d: error: ...``."""

    def error(self, message: str) -> NoReturn:
        # one line, whatever argparse wraps, and the arguments it quotes (unrecognized ones are quoted
        # raw) with their control characters escaped
        text = one_line(message)
        self.exit(2, f"sph1d: error: {text}; see '{self.prog} --help'\n")
