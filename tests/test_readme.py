"""Every example of the README runs as printed, as a user runs it from a clone of the project
alone (nothing beside it: no ``../shared``).

What is run, found by reading README.md (a new section's examples are picked up as it is
written, nothing to register here):

* every ```` ```python ```` block: as a script of its own, in a fresh interpreter;
* every ```` ```console ```` block: each ``$ COMMAND`` line (continued by a trailing ``\\``) in
  bash; the lines after a command that do not start with ``$`` are output it must print
  (compared with runs of white space collapsed, each line a substring of the output);
* the Quickstart's ```` ```bash ```` block: its first line without the ``pip install .`` that
  the test environment has already done (that install is checked here: every package of
  ``src/`` is listed in pyproject.toml, or ``pip install .`` would leave it out); its second
  line is what ``.ci/run`` runs, on a fresh clone (checked to stay the same line).

Examples run in a temporary folder that looks like the clone's root (its top-level entries
linked in), so relative paths such as ``tests/data/...`` resolve, files the examples write
land there, and nothing outside the clone is reachable by a relative path.

Markers: an HTML comment on the line right before a block (invisible on GitHub) changes how
it is run:

* ``<!-- readme-test: skip REASON -->``: not run (say why; e.g. a block that needs a display);
* ``<!-- readme-test: exit N -->``: every command of the block must exit with N (an example
  of an error), instead of 0.

Blocks of other languages (``yaml``, ``text``, ...) are shown, not run.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    tomllib = pytest.importorskip("tomli")

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
RUN = ("python", "console")
_MARKER = re.compile(r"<!--\s*readme-test:\s*(?P<what>skip|exit)\b\s*(?P<arg>.*?)\s*-->")


@dataclass
class Block:
    lang: str
    text: str
    line: int  # 1-based line of the opening fence
    section: str
    marker: tuple[str, str] | None

    @property
    def id(self) -> str:
        slug = re.sub(r"[^a-z0-9]+", "-", self.section.lower()).strip("-")
        return f"{self.lang}-L{self.line}-{slug}"


def blocks(text: str | None = None) -> list[Block]:
    """The fenced blocks of the README, with their section and marker."""
    lines = (README.read_text(encoding="utf-8") if text is None else text).splitlines()
    out: list[Block] = []
    section = ""
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("#") and not line.startswith("#!"):
            section = line.lstrip("#").strip()
        m = re.match(r"^(\s*)```(\w*)", line)
        if m:
            lang, start = m.group(2), k
            body = []
            k += 1
            while k < len(lines) and not lines[k].strip().startswith("```"):
                body.append(lines[k])
                k += 1
            prev = lines[start - 1] if start > 0 else ""
            mk = _MARKER.search(prev)
            marker = (mk.group("what"), mk.group("arg")) if mk else None
            out.append(Block(lang, "\n".join(body) + "\n", start + 1, section, marker))
        k += 1
    return out


def commands(block: Block) -> list[tuple[str, list[str]]]:
    """A console block's commands, each with the output lines printed after it."""
    out: list[tuple[str, list[str]]] = []
    lines = block.text.splitlines()
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("$ "):
            cmd = line[2:]
            while cmd.rstrip().endswith("\\") and k + 1 < len(lines):
                k += 1
                cmd = cmd.rstrip()[:-1].rstrip() + " " + lines[k].strip()
            out.append((cmd, []))
        elif line.strip() and out:
            out[-1][1].append(line)
        k += 1
    return out


@pytest.fixture(scope="module")
def clone_root(tmp_path_factory) -> Path:
    """A folder that looks like the clone's root: its top-level entries linked in."""
    d = tmp_path_factory.mktemp("clone")
    for entry in ROOT.iterdir():
        if entry.name in (".git",) or entry.name.startswith(".pytest"):
            continue
        (d / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
    return d


def _env() -> dict[str, str]:
    env = dict(os.environ)
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    env.pop("DISPLAY", None)
    return env


def _squash(text: str) -> str:
    return " ".join(text.split())


README_BLOCKS = [b for b in blocks() if b.lang in RUN]


def test_the_readme_has_examples_of_both_kinds():
    langs = {b.lang for b in README_BLOCKS}
    assert langs == {"python", "console"}
    assert sum(len(commands(b)) for b in README_BLOCKS if b.lang == "console") >= 6


@pytest.mark.parametrize("block", README_BLOCKS, ids=lambda b: b.id)
def test_readme_example_runs(block: Block, clone_root: Path):
    if block.marker and block.marker[0] == "skip":
        assert block.marker[1], f"README line {block.line}: a skip marker must say why"
        pytest.skip(f"README line {block.line}: {block.marker[1]}")
    want = int(block.marker[1]) if block.marker and block.marker[0] == "exit" else 0
    if block.lang == "python":
        res = subprocess.run(
            [sys.executable, "-"],
            input=block.text,
            cwd=clone_root,
            env=_env(),
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert res.returncode == want, f"README line {block.line}:\n{res.stderr}"
        assert "Traceback" not in res.stderr or want != 0
        return
    cmds = commands(block)
    assert cmds, f"README line {block.line}: a console block without a '$ ' command"
    for cmd, expected in cmds:
        res = subprocess.run(
            ["bash", "-c", cmd],
            cwd=clone_root,
            env=_env(),
            capture_output=True,
            text=True,
            timeout=600,
        )
        where = f"README line {block.line}: $ {cmd}"
        assert res.returncode == want, f"{where}\n{res.stdout}\n{res.stderr}"
        assert "Traceback" not in res.stderr, f"{where}\n{res.stderr}"
        shown = _squash(res.stdout + "\n" + res.stderr)
        for line in expected:
            assert _squash(line) in shown, f"{where}: does not print {line!r}:\n{res.stdout}"


# ---------------------------------------------------------------------- the Quickstart
def _quickstart() -> list[str]:
    qs = [b for b in blocks() if b.section == "Quickstart" and b.lang == "bash"]
    assert len(qs) == 1, "the Quickstart has one bash block"
    return [ln.strip() for ln in qs[0].text.splitlines() if ln.strip()]


def test_quickstart_first_line(clone_root: Path):
    """``pip install . && pkmtorque reproduce --outdir DIR``: the reproduce part as printed
    (the test environment is installed already), and the figures it promises."""
    first = _quickstart()[0]
    install, sep, rest = first.partition("&&")
    assert install.strip() == "pip install ." and sep, first
    res = subprocess.run(
        ["bash", "-c", rest.strip()],
        cwd=clone_root,
        env=_env(),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    outdir = clone_root / shlex.split(rest)[shlex.split(rest).index("--outdir") + 1]
    figures = sorted(p.name for p in outdir.iterdir())
    assert "2rrr_fig5.png" in figures and "4rrr_peaks.png" in figures
    assert "Table II" in res.stdout and "min-max" in res.stdout


def test_pip_install_dot_would_install_every_package():
    """A regular (not editable) install takes the packages pyproject.toml lists: every
    package under src/ must be there, or ``pip install .`` ships a broken pkmtorque."""
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    setuptools = conf["tool"]["setuptools"]
    src = ROOT / "src"
    found = {
        ".".join(p.parent.relative_to(src).parts)
        for p in src.rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    listed = setuptools.get("packages")
    if isinstance(listed, list):
        missing = sorted(found - set(listed))
        assert not missing, f"pyproject.toml [tool.setuptools] packages misses {missing}"
    else:  # [tool.setuptools.packages.find]: found automatically
        assert isinstance(listed, dict) and "find" in listed, listed


def test_quickstart_second_line_is_what_ci_runs():
    second = _quickstart()[1]
    assert second == 'pip install -e ".[test]" && python -m pytest -q'
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert second in ci, ".ci/run runs the README's second line"
    assert "git clone" in ci  # on a fresh clone, with nothing beside it


# ---------------------------------------------------------------------- the reader itself
def test_the_block_reader():
    text = (
        "# A\n```python\nprint(1)\n```\n## B\n<!-- readme-test: skip needs a display -->\n"
        "```console\n$ pkmtorque show 2rrr \\\n    --open\nmeshcat viewer\n$ true\n```\n"
        "<!-- readme-test: exit 2 -->\n```console\n$ pkmtorque info nope\n```\n```yaml\na: 1\n```\n"
    )
    got = blocks(text)
    assert [(b.lang, b.section, b.marker) for b in got] == [
        ("python", "A", None),
        ("console", "B", ("skip", "needs a display")),
        ("console", "B", ("exit", "2")),
        ("yaml", "B", None),
    ]
    assert commands(got[1]) == [("pkmtorque show 2rrr --open", ["meshcat viewer"]), ("true", [])]
