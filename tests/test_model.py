"""From a spec to a Pinocchio model (model.py): the tree's file errors, and the names only the
model can check (frames, joints of the seed), located at the spec's key and line."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque.model import add_frames, build_tree, config_from_mapping, make_loops
from pkmtorque.spec import FrameDecl, load_spec
from spec_files import BASE, line_of, load_fails, write_2rrr


def test_unknown_loop_frame_lists_valid_names(tmp_path):
    loops = [{"name": "D", "type": "point", "frames": ["bar_endd", "fore_r_tip"]}]
    e = load_fails(
        write_2rrr(tmp_path, loops=loops),
        pk.NameNotFound,
        "bar_endd",
        "bar_end",
        "loops[0].frames[0]",
    )
    assert "bar_end" in e.valid


def test_malformed_urdf_says_line(tmp_path):
    path = write_2rrr(tmp_path)
    text = (tmp_path / "2rrr.urdf").read_text().replace("</link>", "</lnk>", 3)
    (tmp_path / "2rrr.urdf").write_text(text)
    e = load_fails(path, pk.MechanismFileError, "2rrr.urdf", "malformed XML")
    assert e.line is not None


def test_urdf_with_wrong_root(tmp_path):
    path = write_2rrr(tmp_path)
    (tmp_path / "2rrr.urdf").write_text("<?xml version='1.0'?>\n<mujoco/>\n")
    load_fails(path, pk.MechanismFileError, "root element is <mujoco>")


def test_seed_value_of_wrong_length(tmp_path):
    load_fails(
        write_2rrr(tmp_path, seed={"A": [0.1, 0.2]}),
        pk.MechanismFileError,
        "joint 'A' takes 1 value, got 2",
    )


def test_seed_unknown_joint(tmp_path):
    load_fails(write_2rrr(tmp_path, seed={"Q": 0.1}), pk.NameNotFound, "joint 'Q'", "seed.Q")


def test_mimic_joints_are_refused(tmp_path):
    path = write_2rrr(tmp_path)
    text = (tmp_path / "2rrr.urdf").read_text()
    at = text.index('<joint name="F"')
    end = text.index("</joint>", at)
    (tmp_path / "2rrr.urdf").write_text(
        text[:end] + '  <mimic joint="E" multiplier="-1"/>\n  ' + text[end:]
    )
    load_fails(path, pk.MechanismFileError, "joint 'F' is a mimic joint")


def test_unknown_loop_frame_fields(tmp_path):
    loops = [{"name": "D", "type": "point", "frames": ["bar_end", "fore_r_tp"]}]
    path = write_2rrr(tmp_path, loops=loops)
    e = load_fails(path, pk.NameNotFound, "unknown frame 'fore_r_tp'")
    line = line_of(path, "fore_r_tp")
    assert (e.key, e.location, e.value) == ("loops[0].frames[1]", f"{path}:{line}", "fore_r_tp")
    assert (e.kind, e.name) == ("frame", "fore_r_tp") and "fore_r_tip" in e.valid
    assert str(e).startswith(f"{path}:{line}: loops[0].frames[1]: unknown frame 'fore_r_tp' (")


def test_unknown_frame_parent_is_located_at_its_key(tmp_path):
    frames = [*BASE["frames"], {"name": "extra", "parent": "barr"}]
    path = write_2rrr(tmp_path, frames=frames)
    e = load_fails(path, pk.NameNotFound, "unknown frame 'barr'")
    k = len(frames) - 1
    assert e.key == f"frames[{k}].parent"
    assert e.location == f"{path}:{line_of(path, 'parent: barr')}"


def test_a_declared_frame_the_model_has(tmp_path):
    path = write_2rrr(tmp_path, frames=[*BASE["frames"], {"name": "bar", "parent": "arm_l"}])
    e = load_fails(path, pk.MechanismFileError, "frame 'bar' already exists in the model")
    assert e.key == f"frames[{len(BASE['frames'])}].name" and e.line is not None


def test_seed_errors_are_located_at_the_seed_key(tmp_path):
    path = write_2rrr(tmp_path, seed={"A": [0.1, 0.2]})
    e = load_fails(path, pk.MechanismFileError, "joint 'A' takes 1 value, got 2")
    assert (e.path, e.line, e.key) == (str(path), line_of(path, "A:"), "seed.A")
    assert str(e) == f"{path}:{e.line}: seed.A: joint 'A' takes 1 value, got 2"
    path = write_2rrr(tmp_path, seed={"Q": 0.1})
    e = load_fails(path, pk.NameNotFound, "unknown joint 'Q'")
    assert (e.key, e.location) == ("seed.Q", f"{path}:{line_of(path, 'Q:')}")


def test_without_a_spec_errors_name_the_key_but_no_file():
    model = build_tree(URDF / "2rrr.urdf")
    with pytest.raises(pk.NameNotFound) as err:
        config_from_mapping(model, {"Q": 0.1})
    assert err.value.key == "seed.Q" and err.value.location is None
    assert str(err.value) == "seed.Q: unknown joint 'Q' (valid: A, E, C, B, F)"
    with pytest.raises(pk.InputError, match="^seed.A: joint 'A' takes 1 value, got 2$") as err:
        config_from_mapping(model, {"A": [1.0, 2.0]})
    assert not isinstance(err.value, pk.MechanismFileError)
    with pytest.raises(pk.NameNotFound) as err:
        add_frames(model, [FrameDecl("t", "nowhere")])
    assert err.value.key is None and err.value.location is None


def test_seed_over_a_base_configuration():
    model = build_tree(URDF / "2rrr.urdf")
    base = pin.neutral(model) + 0.3
    q = config_from_mapping(model, {"E": -0.2}, base)
    expected = base.copy()
    expected[model.joints[model.getJointId("E")].idx_q] = -0.2
    np.testing.assert_array_equal(q, expected)


def test_make_loops_resolves_the_declared_frames():
    spec = load_spec(URDF / "2rrr.yaml")
    model = build_tree(spec.model_file)
    add_frames(model, spec.frames, spec)
    loops = make_loops(model, spec)
    assert [lp.name for lp in loops] == [lp.name for lp in spec.loops]
    for lp, decl in zip(loops, spec.loops):
        assert model.frames[lp.fid_a].name == decl.frames[0]
        assert model.frames[lp.fid_b].name == decl.frames[1]
