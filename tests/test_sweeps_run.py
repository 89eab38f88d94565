"""Sweeps run (sweeps/run.py, sweeps/evaluate.py): on a Dask cluster the rows a serial run
gives; every row checked against a direct computation or a statics oracle; failed designs
are rows with their reason; interrupted sweeps keep their rows."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import pkmtorque as pk
from conftest import DATA, URDF
from pkmtorque import studies
from pkmtorque.errors import InputError, MissingDependency
from pkmtorque.sweeps import SweepInterrupted, plan_sweep, sweep
from pkmtorque.sweeps import run as run_module

distributed = pytest.importorskip("distributed")

CIRCLE = {"circle": [0.075, 0.25, 0.03], "samples": 48, "hold": {"rz": 0.0}}


def rrr_sweep(tmp_path, name="s.yaml", **changes):
    data = {
        "mechanism": str(URDF / "2rrr_param.yaml"),
        "samples": 16,
        "ranges": {"l1": [0.12, 0.3], "l4": [0.12, 0.3], "l3": [0.05, 0.6], "b": [0.1, 0.2]},
        "random_seed": 3,
        "path": CIRCLE,
        "wrench": [-1.0, -1.0, 0.0],
        "methods": ["nonredundant", "minnorm", "minmax"],
        **changes,
    }
    data = {k: v for k, v in data.items() if v is not None}
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def client():
    """A local cluster of 2 worker processes, shared by the tests of this module."""
    with run_module._workers_ignore_sigint():
        cluster = distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, dashboard_address=":0", silence_logs=50
        )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    path = rrr_sweep(tmp_path_factory.mktemp("serial"))
    return path, sweep(path, workers=0)


# ------------------------------------------------------------------ the same rows anywhere
def test_a_local_cluster_of_two_gives_the_serial_rows(serial, capfd):
    """The default route (a LocalCluster made and closed by the call) against a serial run
    in this process: the same rows, to the last bit, with failed designs among them."""
    path, ser = serial
    capfd.readouterr()
    dist = sweep(path, workers=2)
    assert dist.info["ran_on"] == "on Dask (2 workers)" and ser.info["ran_on"].startswith(
        "serially"
    )
    assert dist.rows == ser.rows
    assert len(ser.rows) == 16 and 0 < len(ser.failed) < 16  # both kinds are compared
    assert ser.check() == [] and dist.check() == []
    assert capfd.readouterr() == ("", "")  # the library prints nothing, nor do the workers


def test_an_existing_cluster_by_client_and_by_address(serial, client):
    path, ser = serial
    assert sweep(path, client).rows == ser.rows
    address = client.scheduler.address
    assert address.startswith("tcp://")
    assert sweep(path, address).rows == ser.rows


def test_rows_equal_a_direct_computation(serial):
    """Each fine row: the mechanism loaded with the design's arguments and the study run on
    it directly, without bundle or sweep."""
    path, ser = serial
    for row in ser.rows:
        args = {n: row[n] for n in ser.parameters}
        try:
            mech = pk.load("2rrr_param", args=args)
            st = studies.run_path(mech, path_poses(), [-1.0, -1.0, 0.0], ser.methods)
        except pk.PkmError as exc:
            assert row["error_type"] == type(exc).__name__ and row["error"] == exc.detail
            continue
        assert row["error"] == "" and row["error_sample"] is None
        for m in ser.methods:
            assert row[f"max_abs_{m}"] == st.max_abs[m]
        assert row["sigma_min"] == float(np.min(st.sigma_min))


def path_poses():
    mech = pk.load("2rrr_param")
    return studies.make_path(mech, **CIRCLE)[0].poses


def test_min_max_against_the_statics_of_the_base_motors(serial):
    """With the bar held level and w = (-1, -1, 0), the bar's and legs' statics give
    tau_A + tau_B = y - x + b/2 whatever the link lengths, so no distribution has a peak
    below max |y - x + b/2| / 2 over the path: an oracle independent of the solver. Where
    the elbows do not dominate, min-max meets it exactly."""
    _, ser = serial
    poses = path_poses()
    met = 0
    for row in ser.rows:
        if row["error"]:
            continue
        bound = float(np.max(np.abs(poses[:, 1] - poses[:, 0] + row["b"] / 2))) / 2
        mm = row["max_abs_minmax"]
        assert mm >= bound * (1 - 1e-9)
        assert mm <= row["max_abs_minnorm"] * (1 + 1e-12)
        met += abs(mm - bound) < 1e-8 * bound
    assert met >= 3


# ------------------------------------------------------------------ failed designs are rows
def test_a_path_through_a_singularity_between_samples(client):
    """The 4-RPR whose base is turned by beta is singular at rz = beta: a path over
    rz in [-0.4, 0.41] crosses it between two samples for beta = -0.2 and 0.2."""
    spec = {
        "mechanism": str(DATA / "rpr4_param.yaml"),
        "parameters": {"beta": [-0.6, -0.2, 0.2, 0.6]},
        "path": {"waypoints": [[0, 0, -0.4], [0, 0, 0.41]], "samples": 50},
        "wrench": [0.0, 0.0, 1.0],
        "methods": ["minnorm", "minmax"],
    }
    res = sweep(spec, client)
    rz = np.linspace(-0.4, 0.41, 50)
    fine = [r["beta"] for r in res.rows if not r["error"]]
    assert fine == [-0.6, 0.6]
    for row in res.failed:
        k = row["error_sample"]
        assert row["error_type"] == "SingularityError"
        assert f"actuation singularity between samples {k} and {k + 1}" in row["error"]
        assert rz[k] < row["beta"] < rz[k + 1]
        assert row["max_abs_minmax"] is None and row["sigma_min"] is None
    for row in res.rows:
        if not row["error"]:
            mech = pk.load(DATA / "rpr4_param.yaml", args={"beta": row["beta"]})
            poses = np.column_stack([0 * rz, 0 * rz, rz])
            st = studies.run_path(mech, poses, [0.0, 0.0, 1.0], ["minmax"])
            assert row["max_abs_minmax"] == st.max_abs["minmax"]


def test_designs_that_cannot_assemble_or_are_refused_by_their_xacro_file(tmp_path):
    path = rrr_sweep(
        tmp_path,
        samples=None,
        ranges=None,
        random_seed=None,
        parameters={"l3": [0.15, 1.0], "l1": [-0.2, 0.2]},
    )
    res = sweep(path, workers=0)
    kinds = {(r["l3"], r["l1"]): r["error_type"] for r in res.rows}
    assert kinds == {
        (0.15, -0.2): "MechanismFileError",
        (0.15, 0.2): "",
        (1.0, -0.2): "MechanismFileError",
        (1.0, 0.2): "AssemblyError",
    }
    assert "every link length (l1 to l5) must be positive" in res.rows[0]["error"]
    assert "cannot close the loops" in res.rows[3]["error"]
    assert res.failures() == {"MechanismFileError": 2, "AssemblyError": 1}


def test_workers_read_no_file_of_the_user(tmp_path, client):
    """Planned, then the mechanism's files deleted: the cluster still builds every design
    from the text shipped to it."""
    for f in ("2rrr_param.yaml", "2rrr.urdf.xacro"):
        shutil.copy(URDF / f, tmp_path / f)
    path = rrr_sweep(tmp_path, mechanism="2rrr_param.yaml", samples=4)
    plan = plan_sweep(path)
    want = sweep(plan, workers=0)
    for f in ("2rrr_param.yaml", "2rrr.urdf.xacro", "s.yaml"):
        (tmp_path / f).unlink()
    got = sweep(plan, client)
    assert got.rows == want.rows and not got.failed
    # on a worker, the copy lives in the worker's own scratch space (Dask removes it)
    folder, scratch = client.submit(_where_on_worker, plan.bundle, pure=False).result()
    assert Path(folder).parent == Path(scratch) and Path(folder).is_relative_to(scratch)


def _where_on_worker(bundle):
    return str(bundle.folder()), distributed.get_worker().local_directory


# ------------------------------------------------------------------ interrupted, progress
class StopAfter:
    def __init__(self, n):
        self.n, self.calls = n, []

    def __call__(self, label, done, total):
        self.calls.append((label, done, total))
        if done >= self.n:
            raise KeyboardInterrupt


def test_an_interrupted_serial_sweep_keeps_its_rows(tmp_path, serial):
    path, ser = serial
    with pytest.raises(SweepInterrupted) as info:
        sweep(path, workers=0, progress=StopAfter(3))
    part = info.value.result
    assert isinstance(info.value, KeyboardInterrupt)
    assert len(part) == 3 and part.total == 16 and not part.complete
    assert part.rows == ser.rows[:3] and part.check() == []


def test_an_interrupted_distributed_sweep_keeps_its_rows(serial, client):
    path, ser = serial
    stop = StopAfter(1)
    with pytest.raises(SweepInterrupted) as info:
        sweep(path, client, progress=stop)
    part = info.value.result
    assert 1 <= len(part) < 16
    by_design = {r["design"]: r for r in ser.rows}
    assert all(r == by_design[r["design"]] for r in part.rows)
    assert client.submit(sum, [1, 2]).result() == 3  # the cluster is still usable
    assert stop.calls[0] == ("designs", 0, 16)


def test_progress_reaches_the_total(serial, client):
    path, _ = serial
    calls = []
    sweep(path, client, progress=lambda *a: calls.append(a))
    assert calls[0] == ("designs", 0, 16) and calls[-1] == ("designs", 16, 16)
    assert [c[1] for c in calls] == sorted(c[1] for c in calls)


def test_many_small_batches_come_back_in_design_order(tmp_path, client):
    path = rrr_sweep(tmp_path, samples=70, path={**CIRCLE, "samples": 8})
    res = sweep(path, client)
    assert [r["design"] for r in res.rows] == list(range(70)) and res.complete
    assert run_module._batch_size(70, 2) == 4 and run_module._batch_size(10**6, 2) == 64


# ------------------------------------------------------------------ where it cannot run
def test_an_unreachable_scheduler(serial, monkeypatch):
    monkeypatch.setattr(run_module, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(InputError) as info:
        sweep(serial[0], "tcp://127.0.0.1:1")
    assert info.value.key == "client" and "cannot reach the Dask scheduler" in str(info.value)


def test_without_dask_the_serial_route_still_runs(serial, monkeypatch):
    path, ser = serial
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MissingDependency, match="pip install 'dask\\[distributed\\]'"):
        sweep(path, workers=2)
    assert sweep(path, workers=0).rows == ser.rows


@pytest.mark.parametrize("workers", [-1, 1.5, True])
def test_bad_worker_counts(serial, workers):
    with pytest.raises(InputError) as info:
        sweep(serial[0], workers=workers)
    assert info.value.key == "workers"


def test_pk_sweep_is_the_function(serial):
    import pkmtorque.sweeps  # noqa: F401  (importing the package keeps pk.sweep the function)

    assert pk.sweep is sweep and callable(pk.sweep)


# ------------------------------------------------------------------ with the design tools
def test_grid_rows_equal_the_workspace_map(tmp_path):
    design = pytest.importorskip("pkmtorque.design")
    grid = {"x": [0.05, 0.1, 4], "y": [0.23, 0.27, 3], "hold": {"rz": 0.0}}
    path = rrr_sweep(
        tmp_path,
        samples=None,
        ranges=None,
        random_seed=None,
        path=None,
        grid=grid,
        parameters={"l1": [0.2, 0.24]},
        methods=["minnorm", "minmax"],
    )
    res = sweep(path, workers=0)
    for row in res.rows:
        mech = pk.load("2rrr_param", args={"l1": row["l1"]})
        ws = design.workspace(mech, {"x": (0.05, 0.1, 4), "y": (0.23, 0.27, 3)}, hold={"rz": 0})
        assert row["points"] == 12 and row["reachable"] == int(ws.reachable.sum())
        d = pk.distribute(ws.j[ws.regular], [-1.0, -1.0, 0.0], "minmax")
        assert row["max_abs_minmax"] == pytest.approx(float(np.abs(d.tau).max()), rel=1e-12)


def test_layout_rows_equal_the_best_layout(tmp_path):
    design = pytest.importorskip("pkmtorque.design")
    path = rrr_sweep(
        tmp_path,
        samples=None,
        ranges=None,
        random_seed=None,
        parameters={"l1": [0.2, 0.24]},
        layouts={"candidates": ["A", "E", "C", "B", "F"], "count": 4},
        methods=["minmax"],
    )
    res = sweep(path, workers=0)
    poses = path_poses()
    for row in res.rows:
        mech = pk.load("2rrr_param", args={"l1": row["l1"]})
        best = design.layouts(
            mech, "A,E,C,B,F", 4, poses=poses, wrench=[-1, -1, 0], methods=["minmax"]
        ).best()
        assert row["layout"] == ",".join(best.actuated)
        assert row["max_abs_minmax"] == pytest.approx(best.max_abs, rel=1e-12)
