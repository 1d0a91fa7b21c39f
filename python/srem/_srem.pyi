"""Type stubs of the native module ``srem._srem`` (re-exported by ``srem``)."""

from __future__ import annotations

import os
from typing import Any, Callable, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class SremError(Exception):
    """Any failure of srem, carrying what ``srem plan --json``'s error carries."""

    kind: str
    """The CLI's error kind: "parse", "grounding", "limit", "field", "json", "invalid", "io", "input", …"""
    message: str
    """What went wrong, with its context."""
    span: Optional[tuple[int, int]]
    """The ``[start, end)`` byte span in the instruction, for errors about its text."""
    suggestions: list[str]
    """"Did you mean" replacements for the text at ``span``, nearest first."""
    candidates: list[str]
    """A grounding error's object ids that could have been meant."""

class ParseError(SremError):
    """The instruction has text the parser cannot read."""

class GroundingError(SremError):
    """A noun phrase grounds to no object, or a singular phrase to several."""

class LimitError(SremError):
    """A request is larger than a limit that bounds the time or memory of one step."""

class Object:
    """One object on the table: world metres and radians."""

    id: str
    category: str
    color: str
    rgb: Optional[tuple[int, int, int]]
    size: tuple[float, float, float]
    """Full extents along x, y, z, metres."""
    position: tuple[float, float, float]
    """Centre, world metres."""
    yaw: float
    """Turn about z, radians."""
    round: bool
    """Whether its category is round (cylinder, cone, ring, bowl, plate)."""
    display_rgb: tuple[int, int, int]
    """``rgb``, else the project's display colour of its colour word, else grey."""

class Scene:
    """A table and its objects: the version-1 scene file, validated field by field."""

    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> Scene:
        """The scene file at ``path`` (``*.scene.json``)."""
    @staticmethod
    def from_dict(value: dict[str, Any]) -> Scene:
        """The scene of a dict in the file's layout (``version``, ``workspace``, ``objects``)."""
    @staticmethod
    def from_json(text: str) -> Scene:
        """The scene of a JSON text in the file's layout."""
    @staticmethod
    def default() -> Scene:
        """The default scene (``scenes/default.scene.json``, embedded)."""
    @property
    def objects(self) -> list[Object]:
        """The objects, in file order."""
    @property
    def workspace(self) -> dict[str, list[float]]:
        """Where objects may stand: ``{"x": [min, max], "y": [min, max]}``, world metres."""
    def object(self, id: str) -> Object:
        """The object with id ``id``."""
    def with_position(self, id: str, x: float, y: float) -> Scene:
        """This scene with object ``id`` standing at (``x``, ``y``), validated."""
    def to_json(self) -> str:
        """The scene file's JSON text."""
    def to_dict(self) -> dict[str, Any]:
        """The scene as a dict in the file's layout."""
    def __len__(self) -> int: ...

class Concept:
    """One concept of a library: its card."""

    name: str
    kind: Literal["relation", "shape"]
    words: list[str]
    threshold: Optional[float]
    trained: bool
    card: dict[str, Any]

class Library:
    """The concepts the planner knows."""

    @staticmethod
    def shipped() -> Library:
        """The shipped library (left, right, behind, front, inside, circle, line)."""
    @staticmethod
    def load(folder: Union[str, os.PathLike[str]]) -> Library:
        """The library in ``folder`` (``NAME.card.json`` + ``NAME.net`` files)."""
    @staticmethod
    def default() -> Library:
        """``scenes/concepts`` of the working directory if it exists, else the shipped library."""
    @property
    def concepts(self) -> list[Concept]:
        """Every concept, in the library's order."""
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...

class Program:
    """What an instruction asks for."""

    text: str
    predicates: list[dict[str, Any]]
    """The predicates as ``srem parse --json`` prints them; spans are ``[start, end)`` byte ranges."""
    terms: Optional[list[dict[str, Any]]]
    """With a scene: each grounded term, objects by id."""
    movable: Optional[list[str]]
    """With a scene: ids of the objects the goal may move."""

class Action:
    """One pick-and-place."""

    pick: str
    position: tuple[float, float, float]
    yaw: float
    temporary: bool

class Verdict:
    """A term of the goal and its concept's verdict."""

    concept: str
    kind: Literal["relation", "shape"]
    subjects: list[str]
    references: list[str]
    members: list[str]
    energy: float
    worst_energy: float
    threshold: float
    satisfied: bool
    """``worst_energy < threshold``."""

class Plan:
    """An instruction planned in a scene."""

    @property
    def instruction(self) -> str: ...
    @property
    def scene(self) -> Scene:
        """The scene the plan was made in."""
    @property
    def goal(self) -> list[tuple[str, tuple[float, float, float]]]:
        """``(id, (x, y, z))`` of every object at its goal, scene order (``dict(plan.goal)`` by id)."""
    @property
    def goal_scene(self) -> Scene:
        """The scene with every object at its goal pose."""
    @property
    def moved(self) -> list[str]: ...
    @property
    def actions(self) -> list[Action]: ...
    @property
    def verdicts(self) -> list[Verdict]: ...
    @property
    def all_satisfied(self) -> bool: ...
    @property
    def total(self) -> float: ...
    @property
    def conflicts(self) -> list[dict[str, Any]]: ...
    @property
    def trajectory(self) -> Optional[npt.NDArray[np.float64]]:
        """With ``frames=True``: centres at every step, ``[frame, object, xy]``, world metres."""
    @property
    def energies(self) -> Optional[npt.NDArray[np.float64]]:
        """With ``frames=True``: each term's energy at every step, ``[frame, term]``."""
    @property
    def totals(self) -> Optional[npt.NDArray[np.float64]]:
        """With ``frames=True``: the total the sampler minimises, ``[frame]``."""
    def to_json(self) -> str:
        """The plan as ``srem plan --json`` prints it."""

class Landscape:
    """A goal's energy as one object moves over a grid of the workspace."""

    object_id: str
    energy: npt.NDArray[np.float32]
    """``[row, col]``, rows along world x, columns along world y."""
    grad: npt.NDArray[np.float32]
    """``[row, col, (d/dx, d/dy)]``, per metre."""
    x_range: tuple[float, float]
    y_range: tuple[float, float]

class ActionReport:
    """How one pick-and-place ended in the simulator."""

    index: int
    round: int
    pick: str
    outcome: Literal["placed", "pick_failed", "dropped", "unreachable", "timeout"]
    reason: Optional[str]
    error_xy_m: float
    sim_s: float

class SimFrames:
    """The simulator's frames as arrays (one row per frame)."""

    time_s: npt.NDArray[np.float64]
    """``[frame]``, simulated seconds."""
    joints: npt.NDArray[np.float64]
    """``[frame, 6]``, radians."""
    links: npt.NDArray[np.float64]
    """The arm's link capsules, ``[frame, link, end, xyz]``, world metres."""
    link_radii_m: npt.NDArray[np.float64]
    link_names: list[str]
    positions: npt.NDArray[np.float64]
    """Object centres, ``[frame, object, xyz]``, world metres."""
    rotations_xyzw: npt.NDArray[np.float64]
    """Object orientations, ``[frame, object, (x, y, z, w)]``."""
    held: list[Optional[str]]

class Execution:
    """A plan carried out in the simulator."""

    loop: Literal["open", "closed"]
    rounds: int
    actions: list[ActionReport]
    outcomes: list[str]
    final_scene: Scene
    final_objects: list[dict[str, Any]]
    checks: list[dict[str, Any]]
    state_hash: str
    sim_s: float
    frames: Optional[SimFrames]
    report: dict[str, Any]
    """The whole ``execution`` object as ``srem plan --execute sim --json`` prints it."""

class Camera:
    """A calibrated pinhole camera (docs/formats.md's camera file)."""

    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> Camera: ...
    @staticmethod
    def from_dict(value: dict[str, Any]) -> Camera: ...
    @staticmethod
    def view(name: Literal["top", "front", "left", "right"]) -> Camera:
        """The simulator's RealSense D415 camera of that name."""
    @property
    def size_px(self) -> tuple[int, int]: ...
    def to_dict(self) -> dict[str, Any]: ...

class TrainedConcept:
    """A trained concept: its card and weights, and the library it joined."""

    @property
    def name(self) -> str: ...
    @property
    def card(self) -> dict[str, Any]: ...
    @property
    def library(self) -> Library:
        """The library given to ``train`` with this concept added."""
    def save(self, folder: Union[str, os.PathLike[str]]) -> None:
        """Writes the concept into a library folder as ``srem train`` does."""

def parse(text: str, scene: Optional[Scene] = None, library: Optional[Library] = None) -> Program:
    """Reads ``text`` with the library's words and, given ``scene``, grounds it there.

    Raises ``ParseError`` / ``GroundingError`` with ``.span`` and ``.suggestions``."""

def plan(
    scene: Scene,
    text: str,
    library: Optional[Library] = None,
    seed: int = 0,
    steps: Optional[int] = None,
    chains: Optional[int] = None,
    frames: bool = False,
) -> Plan:
    """Reads, grounds and plans ``text`` in ``scene``; releases the GIL while it samples.

    Raises ``ParseError``, ``GroundingError``, ``LimitError``; Ctrl-C raises ``KeyboardInterrupt``."""

def landscape(
    plan: Plan, object_id: str, grid: int = 64, term: Optional[int] = None, frame: Optional[int] = None
) -> Landscape:
    """The energy landscape of ``object_id`` under the plan's goal (all terms, or ``term``),
    the others at the goal (or at trajectory frame ``frame``)."""

def execute_sim(
    plan: Plan, loop: Literal["open", "closed"] = "open", frames: bool = False, frame_every: int = 8
) -> Execution:
    """Carries ``plan`` out on the simulated UR5e; releases the GIL."""

def perceive(
    rgb: npt.NDArray[np.uint8], depth: npt.NDArray[np.float32], camera: Camera
) -> Scene:
    """The scene of what the camera sees: ``rgb`` ``[H, W, 3]``, ``depth`` ``[H, W]`` z-depth in metres."""

def render(
    scene: Scene, view: Literal["top", "front", "left", "right"] = "top", noise_seed: Optional[int] = None
) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.float32], Camera]:
    """The simulator's camera ``view`` looking at ``scene``: ``(rgb, depth, camera)``."""

def train(
    example_set: Union[str, os.PathLike[str], dict[str, Any]],
    library: Optional[Library] = None,
    *,
    steps: Optional[int] = None,
    seed: int = 0,
    progress: Optional[Callable[[dict[str, Any]], Optional[bool]]] = None,
) -> TrainedConcept:
    """Trains the concept of ``example_set`` and adds it to ``library``; ``progress`` is called
    after every step and may return False to cancel."""
