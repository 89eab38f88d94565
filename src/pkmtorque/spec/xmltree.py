"""XML files (URDF, MJCF) parsed with the line of every element, and native parsers kept quiet.

:func:`parse_xml` reads a file into an ElementTree whose elements' lines are remembered, so
that the URDF and MJCF checks locate their errors at ``file:line``. :func:`quiet_stderr`
captures what a native parser (urdfdom, Pinocchio's MJCF reader) writes on the process's
standard error, so that its multi-line ``Error:`` reports never precede pkmtorque's own
one-line message; the captured text is handed back for that message.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from ..errors import MechanismFileError

__all__ = ["XmlFile", "parse_xml", "quiet_stderr", "Captured"]


@dataclass
class XmlFile:
    """An XML file parsed with the line of every element.

    Attributes:
        path: the file.
        root: its root element.
        lines: element -> 1-based line of its start tag.
    """

    path: Path
    root: ET.Element
    lines: dict[ET.Element, int] = field(default_factory=dict, repr=False)

    def line(self, el: ET.Element) -> int | None:
        """The line of an element's start tag (``None`` for an element built in code)."""
        return self.lines.get(el)

    def error(self, el: ET.Element | None, message: str, **fields) -> MechanismFileError:
        """An error about an element, at its line (``key=``, ``value=``: the error's fields)."""
        return MechanismFileError(
            self.path, message, self.line(el) if el is not None else None, **fields
        )

    def location(self, el: ET.Element) -> str:
        """Where an element is: ``file:line`` (``file`` when the line is unknown)."""
        line = self.line(el)
        return f"{self.path}:{line}" if line is not None else str(self.path)


def parse_xml(path: str | Path, text: str | None = None) -> XmlFile:
    """Parse an XML file (or ``text``, named by ``path``: an expanded xacro file), remembering
    the line of every element.

    Raises:
        MechanismFileError: no such file, a folder, unreadable, or malformed XML (with the
            parser's words and line).
    """
    path = Path(path)
    try:
        text = path.read_bytes() if text is None else text.encode("utf-8")
    except IsADirectoryError:
        raise MechanismFileError(path, "is a folder, not an XML file") from None
    except FileNotFoundError:
        raise MechanismFileError(path, "no such file") from None
    except (OSError, ValueError) as exc:
        why = getattr(exc, "strerror", None) or exc
        raise MechanismFileError(path, f"cannot read: {why}") from None
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate()
    lines: dict[ET.Element, int] = {}

    def start(tag: str, attrs: dict[str, str]) -> None:
        lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(text, True)
        root = builder.close()
    except expat.ExpatError as exc:
        raise MechanismFileError(
            path, f"malformed XML: {expat.ErrorString(exc.code)}", exc.lineno
        ) from None
    except (AssertionError, SyntaxError):  # TreeBuilder on a document it cannot close
        raise MechanismFileError(path, "malformed XML: no root element") from None
    return XmlFile(path, root, lines)


@dataclass
class Captured:
    """What a native library wrote on standard error inside :func:`quiet_stderr`."""

    text: str = ""

    def first_error(self) -> str:
        """The first ``Error:`` report on one line (urdfdom's wording), or ``""``."""
        for raw in self.text.splitlines():
            line = raw.strip()
            if line.startswith("Error:"):
                return " ".join(line[len("Error:") :].split())
        return ""


@contextlib.contextmanager
def quiet_stderr() -> Iterator[Captured]:
    """Capture the process's file descriptor 2 (native code writes there, not to
    ``sys.stderr``) for the duration of the block; the text lands in the yielded object.

    Where descriptor 2 cannot be duplicated (it is closed), the block runs uncaptured.
    """
    out = Captured()
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield out
        return
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out.text = tmp.read().decode("utf-8", "replace")
