"""A fuzz test of the mechanism loader (hypothesis): mutated mechanism files — values swapped
for other YAML values, keys dropped or added, text cut or garbled, URDF attributes replaced —
load or raise a PkmError, never anything else; through the CLI, exit 0, 1 or 2 with one line
on standard error, never a traceback."""

from __future__ import annotations

import shutil

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from conftest import URDF
from pkmtorque.cli import main
from spec_files import BASE

URDF_TEXT = (URDF / "2rrr.urdf").read_text()
KEYS = sorted(BASE)

#: YAML values of every kind, some of them hostile
VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**400), max_value=10**400)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["A", "tool", "x", "rz", "bar_end", "point", "frame", "2rrr.urdf", "\n"]),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=8,
)
#: text garbling: YAML tags, anchors, aliases, flow and block markers
JUNK = st.sampled_from(
    [
        "!!float abc",
        "!!bool maybe",
        "&a",
        "*a",
        "*nope",
        "{",
        "]",
        ": :",
        "- -",
        "\t",
        "<<: *a",
        "\x00",
        "é",
    ]
)


def _files(tmp_path, text: str, urdf: str = URDF_TEXT):
    (tmp_path / "2rrr.urdf").write_text(urdf)
    path = tmp_path / "m.yaml"
    path.write_text(text)
    return path


def _load(path):
    try:
        pk.load(path)
    except pk.PkmError as exc:
        assert "\n" not in str(exc)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    drop=st.sets(st.sampled_from(KEYS), max_size=3),
    change=st.dictionaries(
        st.sampled_from([*KEYS, "locked", "rank_tol", "urdf", "mjcf"]), VALUES, max_size=3
    ),
)
def test_mutated_mapping_loads_or_raises_a_pkm_error(tmp_path, drop, change):
    data = {k: v for k, v in BASE.items() if k not in drop}
    data.update(change)
    try:
        text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    except (yaml.YAMLError, OverflowError):
        return
    _load(_files(tmp_path, text))


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    cut=st.integers(min_value=0, max_value=2000),
    junk=JUNK,
    at=st.integers(min_value=0, max_value=2000),
)
def test_garbled_text_loads_or_raises_a_pkm_error(tmp_path, cut, junk, at):
    text = yaml.safe_dump(BASE, sort_keys=False)
    text = text[: at % (len(text) + 1)] + junk + text[at % (len(text) + 1) :]
    _load(_files(tmp_path, text[: max(cut, len(text) // 2)]))


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    attr=st.sampled_from(
        ["xyz", "rpy", "lower", "upper", "link", "name", "type", "effort", "value"]
    ),
    which=st.integers(min_value=0, max_value=40),
    value=st.sampled_from(
        ["", "abc", "0 0 0", "nan nan nan", "1e999", "base", "A", "fixed", "-1", "1 2"]
    ),
)
def test_mutated_urdf_loads_or_raises_a_pkm_error(tmp_path, attr, which, value):
    marks = [k for k in range(len(URDF_TEXT)) if URDF_TEXT.startswith(f' {attr}="', k)]
    if not marks:
        return
    start = marks[which % len(marks)] + len(attr) + 3
    end = URDF_TEXT.index('"', start)
    urdf = URDF_TEXT[:start] + value + URDF_TEXT[end:]
    _load(_files(tmp_path, yaml.safe_dump(BASE, sort_keys=False), urdf))


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(change=st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=2))
def test_mutated_files_through_the_cli(tmp_path, capsys, change):
    try:
        text = yaml.safe_dump({**BASE, **change}, sort_keys=False, allow_unicode=True)
    except (yaml.YAMLError, OverflowError):
        return
    path = _files(tmp_path, text)
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    code = main(["info", str(path)])
    out, err = capsys.readouterr()
    assert code in (0, 1, 2)
    assert "Traceback" not in err
    if code:
        assert err.startswith("error: ") and err.count("\n") == 1
