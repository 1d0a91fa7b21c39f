"""SREM Workbench from Python.

An instruction becomes a goal layout by summing one learned energy per spatial predicate and
minimising the sum with Langevin dynamics; the simulated UR5e carries the plan out. Every number
comes from the workspace's Rust packages (the native module ``srem._srem``); this package only
re-exports them, and ``srem.viser`` shows them in viser.

    >>> import srem
    >>> scene = srem.Scene.load("scenes/default.scene.json")
    >>> plan = srem.plan(scene, "put the red cube left of the blue bowl", frames=True)
    >>> plan.trajectory.shape    # (frame, object, xy)
"""

from ._srem import (
    Action,
    ActionReport,
    Camera,
    Concept,
    Execution,
    GroundingError,
    Landscape,
    Library,
    LimitError,
    Object,
    ParseError,
    Plan,
    Program,
    Scene,
    SimFrames,
    SremError,
    TrainedConcept,
    Verdict,
    __version__,
    execute_sim,
    landscape,
    parse,
    perceive,
    plan,
    render,
    train,
)

__all__ = [
    "Action",
    "ActionReport",
    "Camera",
    "Concept",
    "Execution",
    "GroundingError",
    "Landscape",
    "Library",
    "LimitError",
    "Object",
    "ParseError",
    "Plan",
    "Program",
    "Scene",
    "SimFrames",
    "SremError",
    "TrainedConcept",
    "Verdict",
    "__version__",
    "execute_sim",
    "landscape",
    "parse",
    "perceive",
    "plan",
    "render",
    "train",
]
