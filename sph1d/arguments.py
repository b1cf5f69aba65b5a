"""Command-line parsing shared by sph1d's commands: a usage error is one ``sph1d: error:`` line.

argparse's own report of a usage error is the whole usage block and then
``PROG: error: MESSAGE``; every other error of the command line is one line
starting with ``sph1d:``, so scripts (and people) can read the last line of
stderr whatever went wrong. :class:`ArgumentParser` prints the message alone,
naming the ``--help`` that shows the usage, and exits with status 2 as
argparse does.
"""

from __future__ import annotations

import argparse
from typing import NoReturn


class ArgumentParser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose usage errors are one line: ``sph1d: error: ...``."""

    def error(self, message: str) -> NoReturn:
        text = " ".join(message.splitlines())  # one line, whatever argparse wraps
        self.exit(2, f"sph1d: error: {text}; see '{self.prog} --help'\n")
