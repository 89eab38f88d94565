"""The line-tracking YAML reader (spec/yaml_io.py): every failure one located line, and the
dotted-key line map that locates every later error."""

from __future__ import annotations

import pytest

import pkmtorque as pk
from pkmtorque.errors import MechanismFileError
from pkmtorque.spec.yaml_io import line_map, read_yaml
from spec_files import load_fails, write_2rrr


def test_missing_file_names_the_path(tmp_path):
    e = load_fails(tmp_path / "nope.yaml", pk.MechanismFileError, "nope.yaml", "no such file")
    assert isinstance(e, pk.PkmError)


def test_malformed_yaml_says_line(tmp_path):
    path = write_2rrr(tmp_path)
    path.write_text(path.read_text() + "seed: {A: [1, 2\n")
    e = load_fails(path, pk.MechanismFileError, "malformed YAML")
    assert e.line is not None and f":{e.line}:" in str(e)


def test_line_map_names_every_key_and_item(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(
        "name: x\n"  # 1
        "loops:\n"  # 2
        "  - name: D\n"  # 3
        "    frames:\n"  # 4
        "      - a\n"  # 5
        "      - b\n"  # 6
        "seed: {A: 0.1,\n"  # 7
        "  B: [1, 2]}\n"  # 8
    )
    lines = line_map(read_yaml(path))
    assert lines["name"] == 1 and lines["loops"] == 2
    assert lines["loops[0]"] == 3 and lines["loops[0].name"] == 3
    assert lines["loops[0].frames"] == 4
    assert (lines["loops[0].frames[0]"], lines["loops[0].frames[1]"]) == (5, 6)
    assert (lines["seed"], lines["seed.A"], lines["seed.B"], lines["seed.B[1]"]) == (7, 7, 8, 8)


def test_line_map_of_plain_data_is_empty():
    assert line_map({"a": [1, {"b": 2}]}) == {}
    assert line_map(None) == {}


def test_read_yaml_gives_plain_values(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("a: [1, {b: 2.5}]\nc: text\n")
    data = read_yaml(path)
    assert data == {"a": [1, {"b": 2.5}], "c": "text"}
    assert isinstance(data, dict) and isinstance(data["a"], list)


def test_read_yaml_is_safe(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("a: !!python/object/apply:os.system ['echo no']\n")
    with pytest.raises(MechanismFileError, match="malformed YAML") as err:
        read_yaml(path)
    assert err.value.line == 1


def test_read_yaml_folder_and_undecodable_file(tmp_path):
    with pytest.raises(MechanismFileError, match="is a folder") as err:
        read_yaml(tmp_path)
    assert err.value.location == str(tmp_path) and err.value.line is None
    path = tmp_path / "latin.yaml"
    path.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(MechanismFileError, match="cannot read"):
        read_yaml(path)


def test_malformed_yaml_error_fields(tmp_path):
    path = write_2rrr(tmp_path)
    n = len(path.read_text().splitlines())
    path.write_text(path.read_text() + "seed: {A: [1, 2\n")
    e = load_fails(path, pk.MechanismFileError, "malformed YAML")
    assert e.path == str(path) and e.key is None
    assert e.line > n and e.location == f"{path}:{e.line}"


# ---------------------------------------------------------------- a hostile-input audit
@pytest.mark.parametrize(
    "text,fragment,line",
    [
        ("a: " + "[" * 5000 + "]" * 5000 + "\n", "nested deeper than 64 levels", 1),
        ("a: " + "{b: " * 5000 + "1" + "}" * 5000 + "\n", "nested deeper than 64 levels", 1),
        ("name: x\nseed: {A: !!float abc}\n", "'abc' is not a valid !!float", 2),
        ("name: x\nlimits: {A: !!bool maybe}\n", "'maybe' is not a valid !!bool", 2),
        (
            "name: x\nstudy: {t: !!timestamp 2001-99-99}\n",
            "'2001-99-99' is not a valid !!timestamp",
            2,
        ),
        (
            "name: x\nactuated: [A]\nseed: {}\nactuated: [B, A]\n",
            "key 'actuated' is given twice",
            4,
        ),
        ("a: &a [*a]\n", "an alias (*name) refers to a node that holds it", 1),
    ],
)
def test_hostile_yaml_is_one_located_line(tmp_path, text, fragment, line):
    path = tmp_path / "m.yaml"
    path.write_text(text)
    e = load_fails(path, pk.MechanismFileError, "refused YAML", fragment)
    assert e.line == line


def test_an_alias_bomb_is_refused_at_once(tmp_path):
    """10^9 expansions: refused before anything is expanded (it hung with 3.6 GB before)."""
    import time

    lines = ["a: &a [x, x, x, x, x, x, x, x, x, x]"]
    for k in range(1, 10):
        prev, cur = chr(ord("a") + k - 1), chr(ord("a") + k)
        lines.append(f"{cur}: &{cur} [{', '.join(['*' + prev] * 10)}]")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    t0 = time.perf_counter()
    e = load_fails(path, pk.MechanismFileError, "expand to more than 100000 nodes")
    assert time.perf_counter() - t0 < 2.0 and e.line is not None


def test_aliases_and_merge_keys_within_the_limit_still_work(tmp_path):
    path = write_2rrr(tmp_path, limits=None)
    path.write_text(path.read_text() + "limits: {A: &lim [-1.5, 1.5], B: *lim}\n")
    mech = pk.load(path)
    assert mech.limits["A"] == mech.limits["B"] == (-1.5, 1.5)
    data = read_yaml(_merge(tmp_path))
    assert data["c"] == {"x": 1, "y": 2} and line_map(data)["c.y"] == 4


def _merge(tmp_path):
    path = tmp_path / "merge.yaml"
    path.write_text("base: &b {x: 1}\nc:\n  <<: *b\n  y: 2\n")
    return path


def test_a_400_digit_number_is_a_located_error(tmp_path):
    path = write_2rrr(tmp_path)
    path.write_text(path.read_text().replace("A: 0.67", "A: 1" + "0" * 400, 1))
    e = load_fails(path, pk.MechanismFileError, "seed.A", "expected a finite number, got 1000")
    assert len(str(e)) < 300
