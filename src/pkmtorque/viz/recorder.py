"""An offline stand-in for meshcat's server: it keeps the scene tree in this process, so that
a static page needs no server, no port and no ZeroMQ."""

from __future__ import annotations

from typing import Any

from .page import static_page

__all__ = ["Recorder"]


class Recorder:
    """A stand-in for meshcat's ``ViewerWindow`` that keeps the scene tree in this process,
    as meshcat's server does (``meshcat.Visualizer(window=Recorder())``).

    Attributes:
        tree: meshcat's ``SceneTree``: per node its packed object, transform, properties
            and animation.
    """

    web_url = None
    server_proc = None

    def __init__(self):
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()

    def send(self, command: Any) -> None:
        """Record one meshcat command (what the server would keep of it)."""
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        cmd = data["type"]
        path = [p for p in data.get("path", "").split("/") if p]
        # an animation's thousands of keys in single precision (three.js keeps them as
        # float32 anyway); the scene's geometry and placements as they are
        precision = "single" if cmd == "set_animation" else "double"
        packed = umsgpack.packb(data, force_float_precision=precision)
        if cmd == "set_transform":
            find_node(self.tree, path).transform = packed
        elif cmd == "set_object":
            node = find_node(self.tree, path)
            node.object = packed
            node.properties = []
        elif cmd == "set_property":
            find_node(self.tree, path).properties.append(packed)
        elif cmd == "set_animation":
            find_node(self.tree, path).animation = packed
        elif cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                if path[-1] in parent:
                    del parent[path[-1]]
            else:
                self.tree = SceneTree()

    def commands(self) -> list[bytes]:
        """The packed commands that rebuild the scene, in the order to replay them."""
        from meshcat.servers.tree import walk

        commands: list[bytes] = []
        animations: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                commands.append(node.object)
            commands.extend(node.properties)
            if node.transform is not None:
                commands.append(node.transform)
            if node.animation is not None:
                animations.append(node.animation)
        # the animations last, once every object they bind to exists (meshcat's server
        # sends them in tree order, the root's first)
        return commands + animations

    def get_scene(self) -> str:
        """The static page (what ``Visualizer.static_html()`` asks the window for)."""
        return static_page(self.commands())

    def open(self):  # pragma: no cover - nothing to open
        return self

    def close(self) -> None:
        """Nothing to close (no server)."""
