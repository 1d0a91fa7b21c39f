"""The viser view of a scene, its plan and its simulated execution.

One timeline runs under the Step slider: first every Langevin step of the plan's winning chain
(``Plan.trajectory``), then, once the plan has been executed, every simulator frame
(``SimFrames``: the objects and the arm's link capsules). Every number drawn comes from ``srem``;
this module only places viser nodes.

World frame: metres, z up, the table top at z = 0 (the simulator's frame).
"""

from __future__ import annotations

import threading
import time
from typing import Optional

import numpy as np
import viser

import srem

#: Thickness of the drawn table slab, metres (its top at z = 0).
TABLE_THICKNESS_M = 0.02
#: Margin of the drawn table around the workspace, metres.
TABLE_MARGIN_M = 0.05
#: Height of the landscape plane: just under the table slab, seen through it.
LANDSCAPE_Z_M = -TABLE_THICKNESS_M - 0.002
#: Frames per second of the Play button.
PLAY_FPS = 30.0


def _yaw_wxyz(yaw_rad: float) -> tuple[float, float, float, float]:
    """The quaternion (w, x, y, z) of a turn of ``yaw_rad`` about z."""
    return (float(np.cos(yaw_rad / 2)), 0.0, 0.0, float(np.sin(yaw_rad / 2)))


def _z_to(direction: np.ndarray) -> tuple[float, float, float, float]:
    """The quaternion (w, x, y, z) turning +z onto the unit vector ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    s = float(np.linalg.norm(axis))
    c = float(np.dot(z, direction))
    if s < 1e-9:
        return (1.0, 0.0, 0.0, 0.0) if c > 0 else (0.0, 1.0, 0.0, 0.0)
    half = np.arctan2(s, c) / 2
    axis = axis / s * np.sin(half)
    return (float(np.cos(half)), float(axis[0]), float(axis[1]), float(axis[2]))


def _colormap(values: np.ndarray) -> np.ndarray:
    """``values`` scaled to [0, 1] over their range, as uint8 RGB from dark blue (low energy) to yellow."""
    lo, hi = float(np.min(values)), float(np.max(values))
    t = (values - lo) / (hi - lo) if hi > lo else np.zeros_like(values)
    stops = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], float)
    position = t * (len(stops) - 1)
    k = np.clip(position.astype(int), 0, len(stops) - 2)
    f = (position - k)[..., None]
    return (stops[k] * (1 - f) + stops[k + 1] * f).astype(np.uint8)


def landscape_image(landscape: srem.Landscape) -> np.ndarray:
    """The landscape's energy as the RGB image viser lays under the table. The grid's rows run along
    world x and its columns along y; viser draws an image's pixel columns along its node's +x and,
    the plane turned over about x (a camera image's +y is down), its pixel rows along the node's +y:
    so the image is the grid transposed."""
    return _colormap(landscape.energy.T)


class Viewer:
    """A viser server showing ``scene``: its objects, an instruction box and a Plan button, the
    plan's Langevin trajectory and its execution on one Step slider with a Play button, the energy
    landscape of a chosen object under the table, and drag handles that move objects and re-plan."""

    DEFAULT_INSTRUCTION = "put the red cube left of the blue bowl"

    def __init__(
        self,
        scene: srem.Scene,
        library: Optional[srem.Library] = None,
        *,
        host: str = "127.0.0.1",
        port: int = 8080,
        instruction: str = DEFAULT_INSTRUCTION,
        seed: int = 0,
        verbose: bool = False,
    ) -> None:
        self.scene = scene
        self.library = library if library is not None else srem.Library.default()
        self.plan: Optional[srem.Plan] = None
        self.execution: Optional[srem.Execution] = None
        self.landscape: Optional[srem.Landscape] = None
        self._lock = threading.RLock()
        self._playing = False
        self._stopped = threading.Event()
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.port = self.server.get_port()
        self.server.scene.set_up_direction("+z")
        # From the table's far side, the arm (its base at the origin) behind the table.
        self.server.initial_camera.position = (1.45, 0.45, 0.8)
        self.server.initial_camera.look_at = (0.45, 0.0, 0.05)
        self._add_gui(instruction, seed)
        self._add_table()
        self.object_nodes: dict[str, viser.SceneNodeHandle] = {}
        self.drag_handles: dict[str, viser.TransformControlsHandle] = {}
        self._add_objects()
        self.arm_nodes: dict[str, viser.CylinderHandle] = {}
        self.trail_nodes: list[viser.SceneNodeHandle] = []
        self.landscape_image: Optional[viser.ImageHandle] = None
        self._player = threading.Thread(target=self._play_loop, name="srem-viser-play", daemon=True)
        self._player.start()

    # ---- building the view ----

    def _add_gui(self, instruction: str, seed: int) -> None:
        gui = self.server.gui
        self.instruction_box = gui.add_text("Instruction", initial_value=instruction)
        self.seed_box = gui.add_number("Seed", initial_value=seed, min=0, step=1)
        self.plan_button = gui.add_button("Plan")
        self.loop_dropdown = gui.add_dropdown("Loop", ("open", "closed"), initial_value="open")
        self.execute_button = gui.add_button("Execute in sim", disabled=True)
        self.step_slider = gui.add_slider("Step", min=0, max=1, step=1, initial_value=0, disabled=True)
        self.play_button = gui.add_button("Play", disabled=True)
        ids = [o.id for o in self.scene.objects]
        self.landscape_dropdown = gui.add_dropdown("Landscape of", ["none", *ids], initial_value="none")
        self.replan_on_drag = gui.add_checkbox("Re-plan after a drag", initial_value=True)
        self.status = gui.add_markdown("Type an instruction and press **Plan**.")

        self.plan_button.on_click(lambda _: self.run_plan())
        self.execute_button.on_click(lambda _: self.run_execute())
        self.step_slider.on_update(lambda _: self.show_step(int(self.step_slider.value)))
        self.play_button.on_click(lambda _: self._toggle_play())
        self.landscape_dropdown.on_update(lambda _: self._refresh_landscape())

    def _add_table(self) -> None:
        ws = self.scene.workspace
        (x0, x1), (y0, y1) = ws["x"], ws["y"]
        self.table = self.server.scene.add_box(
            "/table",
            color=(200, 190, 175),
            dimensions=(x1 - x0 + 2 * TABLE_MARGIN_M, y1 - y0 + 2 * TABLE_MARGIN_M, TABLE_THICKNESS_M),
            position=((x0 + x1) / 2, (y0 + y1) / 2, -TABLE_THICKNESS_M / 2),
            opacity=0.6,
        )

    def _add_objects(self) -> None:
        for node in self.object_nodes.values():
            node.remove()
        for handle in self.drag_handles.values():
            handle.remove()
        self.object_nodes, self.drag_handles = {}, {}
        for o in self.scene.objects:
            name = f"/objects/{o.id}"
            if o.round:
                node = self.server.scene.add_cylinder(
                    name, radius=o.size[0] / 2, height=o.size[2], color=o.display_rgb,
                    position=o.position, wxyz=_yaw_wxyz(o.yaw),
                )
            else:
                node = self.server.scene.add_box(
                    name, color=o.display_rgb, dimensions=o.size, position=o.position, wxyz=_yaw_wxyz(o.yaw)
                )
            self.object_nodes[o.id] = node
            handle = self.server.scene.add_transform_controls(
                f"/drag/{o.id}", scale=0.07, active_axes=(True, True, False), disable_rotations=True,
                position=(o.position[0], o.position[1], o.position[2] + o.size[2] / 2),
            )
            handle.on_update(self._drag_callback(o.id))
            self.drag_handles[o.id] = handle

    def _drag_callback(self, object_id: str):
        def on_drag(event: viser.TransformControlsEvent) -> None:
            if event.phase == "end":
                x, y, _ = event.target.position
                self.move_object(object_id, float(x), float(y))
        return on_drag

    # ---- what the buttons do ----

    def run_plan(self, text: Optional[str] = None) -> Optional[srem.Plan]:
        """Plans ``text`` (the instruction box's when None) in the current scene with frames, and
        shows it; a failure is shown in the status line with its suggestions."""
        with self._lock:
            if text is not None:
                self.instruction_box.value = text
            text = self.instruction_box.value
            self.status.content = f"Planning *{text}* …"
            try:
                plan = srem.plan(self.scene, text, self.library, seed=int(self.seed_box.value), frames=True)
            except srem.SremError as err:
                said = f"**{type(err).__name__}**: {err.message}"
                if err.suggestions:
                    said += "  \nDid you mean: " + ", ".join(f"*{s}*" for s in err.suggestions)
                self.status.content = said
                return None
            self.set_plan(plan)
            return plan

    def set_plan(self, plan: srem.Plan, execution: Optional[srem.Execution] = None) -> None:
        """Shows ``plan`` (made in this viewer's scene, or the scene it was made in) and ``execution``."""
        with self._lock:
            if plan.scene != self.scene:
                self.scene = plan.scene
                self._add_objects()
            self.plan, self.execution = plan, execution
            self._add_trails()
            self._rebuild_timeline(start_at_execution=execution is not None)
            self._refresh_landscape()
            verdicts = ", ".join(f"{v.concept} {'✓' if v.satisfied else '✗'}" for v in plan.verdicts)
            self.status.content = f"Planned: moves {', '.join(plan.moved) or 'nothing'}; {verdicts}"
            self.execute_button.disabled = False

    def run_execute(self, loop: Optional[str] = None) -> Optional[srem.Execution]:
        """Carries the current plan out in the simulator (the Loop dropdown's loop when None) and
        puts its frames on the timeline after the plan's."""
        with self._lock:
            if self.plan is None:
                return None
            loop = loop or self.loop_dropdown.value
            self.status.content = f"Executing ({loop} loop) …"
            try:
                execution = srem.execute_sim(self.plan, loop=loop, frames=True)
            except srem.SremError as err:
                self.status.content = f"**{type(err).__name__}**: {err.message}"
                return None
            self.execution = execution
            self._rebuild_timeline(start_at_execution=True)
            self.status.content = f"Executed ({execution.loop} loop): {', '.join(execution.outcomes) or 'nothing to do'}"
            return execution

    def move_object(self, object_id: str, x: float, y: float) -> None:
        """Moves ``object_id`` to (x, y) in the scene (refused when it would leave the workspace)
        and, with "Re-plan after a drag" ticked, plans again."""
        with self._lock:
            try:
                self.scene = self.scene.with_position(object_id, x, y)
            except srem.SremError as err:
                self.status.content = f"Cannot move {object_id}: {err.message}"
                o = self.scene.object(object_id)
                self.drag_handles[object_id].position = (o.position[0], o.position[1], o.position[2] + o.size[2] / 2)
                return
            o = self.scene.object(object_id)
            self.object_nodes[object_id].position = o.position
            self.plan, self.execution = None, None
            self._rebuild_timeline(start_at_execution=False)
            if self.replan_on_drag.value:
                self.run_plan()

    # ---- the timeline ----

    @property
    def n_plan_frames(self) -> int:
        """Langevin steps on the timeline."""
        return 0 if self.plan is None or self.plan.trajectory is None else len(self.plan.trajectory)

    @property
    def n_sim_frames(self) -> int:
        """Simulator frames on the timeline (after the Langevin steps)."""
        frames = None if self.execution is None else self.execution.frames
        return 0 if frames is None else len(frames.time_s)

    def _rebuild_timeline(self, start_at_execution: bool) -> None:
        n = self.n_plan_frames + self.n_sim_frames
        self.step_slider.max = max(n - 1, 1)
        self.step_slider.disabled = n == 0
        self.play_button.disabled = n == 0
        if n == 0:
            self._show_objects_at_start()
            return
        last = self.n_plan_frames if start_at_execution and self.n_sim_frames else self.n_plan_frames - 1
        if int(self.step_slider.value) == last:
            self.show_step(last)
        else:
            self.step_slider.value = last

    def show_step(self, k: int) -> None:
        """Places every node as timeline step ``k`` has it."""
        with self._lock:
            n_plan = self.n_plan_frames
            if 0 <= k < n_plan and self.plan is not None and self.plan.trajectory is not None:
                xy = self.plan.trajectory[k]
                for o, (x, y) in zip(self.scene.objects, xy):
                    self.object_nodes[o.id].position = (float(x), float(y), o.position[2])
                    self.object_nodes[o.id].wxyz = _yaw_wxyz(o.yaw)
                self._show_arm(None)
            elif self.execution is not None and self.execution.frames is not None and 0 <= k - n_plan < self.n_sim_frames:
                frames, j = self.execution.frames, k - n_plan
                for o, p, q in zip(self.scene.objects, frames.positions[j], frames.rotations_xyzw[j]):
                    self.object_nodes[o.id].position = tuple(float(v) for v in p)
                    self.object_nodes[o.id].wxyz = (float(q[3]), float(q[0]), float(q[1]), float(q[2]))
                self._show_arm(j)

    def _show_objects_at_start(self) -> None:
        for o in self.scene.objects:
            self.object_nodes[o.id].position = o.position
            self.object_nodes[o.id].wxyz = _yaw_wxyz(o.yaw)
        self._show_arm(None)

    def _show_arm(self, frame: Optional[int]) -> None:
        """The arm's link capsules at simulator frame ``frame`` (hidden when None)."""
        frames = None if self.execution is None else self.execution.frames
        if frame is None or frames is None:
            for node in self.arm_nodes.values():
                node.visible = False
            return
        for name, (a, b), radius in zip(frames.link_names, frames.links[frame], frames.link_radii_m):
            axis = b - a
            length = float(np.linalg.norm(axis))
            if name not in self.arm_nodes:
                self.arm_nodes[name] = self.server.scene.add_cylinder(
                    f"/arm/{name}", radius=float(radius), height=1.0, color=(90, 110, 140)
                )
            node = self.arm_nodes[name]
            node.visible = True
            node.position = tuple(float(v) for v in (a + b) / 2)
            node.wxyz = _z_to(axis / length) if length > 1e-9 else (1.0, 0.0, 0.0, 0.0)
            node.scale = (1.0, 1.0, max(length + 2 * float(radius), 1e-4))

    def _add_trails(self) -> None:
        """The Langevin path of every object the plan moves, as line segments."""
        for node in self.trail_nodes:
            node.remove()
        self.trail_nodes = []
        if self.plan is None or self.plan.trajectory is None:
            return
        traj = self.plan.trajectory
        for i, o in enumerate(self.scene.objects):
            if o.id not in self.plan.moved or len(traj) < 2:
                continue
            z = np.full((len(traj), 1), 0.002)
            points = np.concatenate([traj[:, i, :], z], axis=1)
            segments = np.stack([points[:-1], points[1:]], axis=1)
            self.trail_nodes.append(
                self.server.scene.add_line_segments(
                    f"/trails/{o.id}", points=segments.astype(np.float32), colors=o.display_rgb, thickness=0.003
                )
            )

    # ---- the landscape ----

    def _refresh_landscape(self) -> None:
        """The landscape of the dropdown's object under the plan's goal, as an image under the table."""
        with self._lock:
            object_id = self.landscape_dropdown.value
            if object_id == "none" or self.plan is None:
                self.landscape = None
                if self.landscape_image is not None:
                    self.landscape_image.visible = False
                return
            self.landscape = srem.landscape(self.plan, object_id, grid=64)
            (x0, x1), (y0, y1) = self.landscape.x_range, self.landscape.y_range
            image = landscape_image(self.landscape)
            self.landscape_image = self.server.scene.add_image(
                "/landscape", image, render_width=x1 - x0, render_height=y1 - y0,
                position=((x0 + x1) / 2, (y0 + y1) / 2, LANDSCAPE_Z_M),
            )

    # ---- playing ----

    def _toggle_play(self) -> None:
        self._playing = not self._playing
        self.play_button.label = "Pause" if self._playing else "Play"

    def _play_loop(self) -> None:
        while not self._stopped.wait(1.0 / PLAY_FPS):
            if not self._playing:
                continue
            n = self.n_plan_frames + self.n_sim_frames
            if n == 0:
                continue
            self.step_slider.value = (int(self.step_slider.value) + 1) % n

    def stop(self) -> None:
        """Stops playing and the server."""
        self._stopped.set()
        self.server.stop()


def show(
    plan: srem.Plan,
    execution: Optional[srem.Execution] = None,
    *,
    library: Optional[srem.Library] = None,
    landscape_of: Optional[str] = None,
    host: str = "127.0.0.1",
    port: int = 8080,
    block: bool = True,
) -> Viewer:
    """Serves ``plan`` (and ``execution``, made with ``frames=True``) in viser on ``host:port``,
    with the energy landscape of object ``landscape_of`` under the table when given. With
    ``block`` it serves until Ctrl-C; without, it returns the viewer at once (notebooks)."""
    viewer = Viewer(plan.scene, library, host=host, port=port, instruction=plan.instruction)
    viewer.set_plan(plan, execution)
    if landscape_of is not None:
        viewer.landscape_dropdown.value = landscape_of
    print(f"srem.viser: http://{host}:{viewer.port}", flush=True)
    if block:
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            viewer.stop()
    return viewer
