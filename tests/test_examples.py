"""Every example script runs and prints the table it promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

EXPECT = {
    "case_2rrr.py": ["minmax", "minnorm", "nonredundant"],
    "case_3rrr.py": ["minmax", "minnorm"],
    "case_4rrr.py": ["minmax", "minnorm"],
    "stewart8.py": ["Plucker", "minmax", "minnorm"],
    "delta4.py": ["idle", "minmax", "minnorm"],
    "dual_arm.py": ["minmax", "minnorm", "left"],
    "dual_arm_dynamics.py": ["static peak", "minmax", "positive work", "weld force", "energy"],
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECT)


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_example_runs(name):
    res = subprocess.run(
        [sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    for word in EXPECT[name]:
        assert word in res.stdout, f"{name}: '{word}' not in its output"
