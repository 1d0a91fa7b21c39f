"""srem.viser: a plan, its energy landscape and its simulated execution in viser.

``python -m srem.viser --scene scenes/default.scene.json`` opens a viser server on loopback with
the table and its objects, an instruction box and a Plan button; ``srem.viser.show(plan)`` does
the same from a script or a notebook with a plan (and an execution) already made.
"""

from ._viewer import Viewer, show

__all__ = ["Viewer", "show"]
