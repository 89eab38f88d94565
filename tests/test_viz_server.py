"""pkmtorque.viz.server: the live viewer, owned by its caller, started and stopped."""

from __future__ import annotations

import urllib.request

from pkmtorque import viz


def test_serve_starts_and_stops_a_local_server(rrr2):
    viewer = viz.serve(rrr2, rrr2.q0)
    try:
        url = viewer.url
        assert isinstance(viewer, viz.LiveViewer) and viewer.running
        assert url.startswith("http://127.0.0.1:") and viewer.scene.url == url
        with urllib.request.urlopen(url, timeout=10) as resp:
            assert resp.status == 200 and b"MeshCat" in resp.read()
        proc = viewer.scene.vis.window.server_proc
    finally:
        viewer.stop()
    assert not viewer.running and proc.poll() is not None
    viewer.stop()  # again: nothing


def test_two_viewers_are_independent(rrr2):
    with viz.serve(rrr2) as a, viz.serve(rrr2) as b:
        assert a.url != b.url and a.running and b.running
        a.stop()
        assert not a.running and b.running
    assert not b.running and "stopped" in repr(b)
