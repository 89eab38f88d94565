"""Shared fixtures: bundled mechanisms, user-style files written to tmp_path."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import settings

import pkmtorque as pk

# property-based tests: a fixed set of examples by default (a red build reproduces as it is),
# fresh random ones with PKMTORQUE_HYPOTHESIS=explore (run that before a release)
settings.register_profile("fixed", derandomize=True)
settings.register_profile("explore", derandomize=False)
_PROFILE = os.environ.get("PKMTORQUE_HYPOTHESIS", "fixed")
if _PROFILE not in ("fixed", "explore"):
    raise pytest.UsageError(f"PKMTORQUE_HYPOTHESIS={_PROFILE!r}: use 'fixed' or 'explore'")
settings.load_profile(_PROFILE)

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "urdf"
DATA = Path(__file__).resolve().parent / "data"
#: Gepetto's example-parallel-robots (BSD-3), vendored with its licence
PEERS = DATA / "example-parallel-robots"


@pytest.fixture(scope="session")
def rrr2():
    return pk.load(URDF / "2rrr.yaml")


@pytest.fixture(scope="session")
def cases():
    """The paper's three case studies (pkmtorque.studies.reproduce), run once."""
    from pkmtorque import studies

    return studies.reproduce()


def write_mechanism(folder: Path, urdf_text: str, spec: dict, name: str = "mech") -> Path:
    """Write a URDF and its YAML sidecar into folder; returns the YAML path."""
    (folder / f"{name}.urdf").write_text(urdf_text)
    spec = dict(spec)
    spec.setdefault("urdf", f"{name}.urdf")
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def fd_actuation(mech, pose, q, h=1e-6):
    """j^T = d q_act / d pose by central differences of IK (planar tasks)."""
    m = len(pose)
    jt = np.zeros((mech.n_actuated, m))
    for i in range(m):
        d = np.zeros(m)
        d[i] = h
        qp = mech.ik(np.asarray(pose) + d, q)
        qm = mech.ik(np.asarray(pose) - d, q)
        jt[:, i] = (mech.actuator_values(qp) - mech.actuator_values(qm)) / (2 * h)
    return jt.T
