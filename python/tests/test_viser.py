"""srem.viser on a free loopback port, checked through viser's own server API (no browser): the
scene nodes exist, planning fills the timeline, the Step slider moves the boxes along the plan's
trajectory and then the simulator's frames, the landscape appears, a drag moves an object."""

import socket

import numpy as np
import pytest

pytest.importorskip("viser")

import srem  # noqa: E402
from srem.viser import Viewer  # noqa: E402
from srem.viser._viewer import landscape_image  # noqa: E402


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def viewer(scene, library):
    v = Viewer(scene, library, port=free_port())
    yield v
    v.stop()


def node_position(viewer, name):
    handle = viewer.server.scene.get_handle_by_name(name)
    assert handle is not None, name
    return np.asarray(handle.position)


def test_the_scene_nodes_exist(viewer, scene):
    assert viewer.server.get_host() == "127.0.0.1"
    assert viewer.server.scene.get_handle_by_name("/table") is not None
    for o in scene.objects:
        assert np.allclose(node_position(viewer, f"/objects/{o.id}"), o.position)
        assert viewer.server.scene.get_handle_by_name(f"/drag/{o.id}") is not None
    assert viewer.step_slider.disabled


def test_the_slider_moves_the_boxes_through_plan_and_execution(viewer, scene):
    plan = viewer.run_plan("put the red cube left of the blue bowl")
    assert plan is not None and plan.moved == ["o1"]
    n_plan = len(plan.trajectory)
    assert viewer.step_slider.max == n_plan - 1 and not viewer.step_slider.disabled
    for k in (0, n_plan // 2, n_plan - 1):
        viewer.step_slider.value = k
        assert np.allclose(node_position(viewer, "/objects/o1")[:2], plan.trajectory[k, 0])
    assert np.allclose(node_position(viewer, "/objects/o1")[:2], dict(plan.goal)["o1"][:2])

    execution = viewer.run_execute("open")
    assert execution is not None and execution.outcomes == ["placed"]
    frames = execution.frames
    n_sim = len(frames.time_s)
    assert viewer.step_slider.max == n_plan + n_sim - 1
    held = frames.held.index("o1")
    viewer.step_slider.value = n_plan + held
    assert np.allclose(node_position(viewer, "/objects/o1"), frames.positions[held, 0])
    tool = viewer.server.scene.get_handle_by_name("/arm/tool")
    assert tool is not None and tool.visible
    viewer.step_slider.value = n_plan + n_sim - 1
    assert np.allclose(node_position(viewer, "/objects/o1"), frames.positions[-1, 0])
    assert np.allclose(node_position(viewer, "/arm/tool"), frames.links[-1, -1].mean(axis=0))


def test_the_landscape_plane_appears_under_the_table(viewer):
    viewer.run_plan("put the red cube left of the blue bowl")
    viewer.landscape_dropdown.value = "o1"
    image = viewer.server.scene.get_handle_by_name("/landscape")
    assert image is not None and image.visible and image.position[2] < 0
    assert viewer.landscape.energy.shape == (64, 64)
    viewer.landscape_dropdown.value = "none"
    assert not image.visible


def test_the_landscape_image_is_darkest_where_the_instruction_holds(scene, library):
    plan = srem.plan(scene, "put the red cube left of the blue bowl", library)
    land = srem.landscape(plan, "o1", grid=64)
    image = landscape_image(land).astype(float).sum(axis=2)
    x, y, _ = dict(plan.goal)["o1"]
    col = int((x - land.x_range[0]) / (land.x_range[1] - land.x_range[0]) * 64)
    row = int((y - land.y_range[0]) / (land.y_range[1] - land.y_range[0]) * 64)
    # Pixel columns along world x, rows along world y: the goal's pixel is among the darkest tenth.
    assert image[row, col] <= np.quantile(image, 0.1)
    # The bowl's far side (right of it, +y) is bright.
    bowl_x, bowl_y, _ = scene.object("o3").position
    far = int((bowl_y + 0.2 - land.y_range[0]) / (land.y_range[1] - land.y_range[0]) * 64)
    assert image[far, col] > np.median(image)


def test_a_bad_instruction_is_said_in_the_status_line(viewer):
    assert viewer.run_plan("put the red cube lfet of the blue bowl") is None
    assert "ParseError" in viewer.status.content and "left" in viewer.status.content


def test_dragging_an_object_moves_it_and_plans_again(viewer):
    viewer.run_plan("put the red cube left of the blue bowl")
    before = viewer.plan
    viewer.move_object("o3", 0.55, -0.2)
    assert viewer.scene.object("o3").position[:2] == (0.55, -0.2)
    assert viewer.plan is not None and viewer.plan is not before
    assert viewer.plan.scene.object("o3").position[:2] == (0.55, -0.2)
    viewer.move_object("o3", 5.0, 0.0)
    assert viewer.scene.object("o3").position[:2] == (0.55, -0.2)
    assert "Cannot move" in viewer.status.content


def test_show_serves_a_plan_without_blocking(scene, library):
    plan = srem.plan(scene, "put the red cube left of the blue bowl", library, frames=True)
    viewer = srem.viser.show(plan, library=library, landscape_of="o1", port=free_port(), block=False)
    try:
        assert viewer.plan is plan and viewer.landscape is not None
    finally:
        viewer.stop()
