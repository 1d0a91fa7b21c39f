"""The srem API on the default scene: plans whose goal satisfies their verdicts, typed exceptions
with spans, arrays of the documented shapes and dtypes, the GIL released while a plan samples."""

import _thread
import json
import signal
import threading
import time

import numpy as np
import pytest

import srem

INSTRUCTION = "put the red cube left of the blue bowl"


def test_scene_loads_and_round_trips(scene):
    assert [o.id for o in scene.objects] == [f"o{i}" for i in range(1, 10)]
    red = scene.object("o1")
    assert (red.color, red.category, red.round) == ("red", "cube", False)
    assert scene.object("o3").round  # a bowl
    assert srem.Scene.from_dict(json.loads(scene.to_json())) == scene
    assert srem.Scene.from_dict(scene.to_dict()) == scene


def test_a_bad_scene_is_a_field_error(scene):
    bad = scene.to_dict()
    bad["objects"][0]["size"][0] = -1.0
    with pytest.raises(srem.SremError) as caught:
        srem.Scene.from_dict(bad)
    assert caught.value.kind == "field"
    assert "size" in caught.value.message


def test_moving_an_object_off_the_table_is_refused(scene):
    moved = scene.with_position("o1", 0.5, 0.1)
    assert moved.object("o1").position[:2] == (0.5, 0.1)
    assert scene.object("o1").position[:2] == (0.35, -0.05)
    with pytest.raises(srem.SremError):
        scene.with_position("o1", 3.0, 0.0)


def test_shipped_library_has_its_concepts(library):
    names = [c.name for c in library.concepts]
    assert names == ["left", "right", "behind", "front", "inside", "circle", "line"]
    assert all(c.trained and c.threshold is not None for c in library.concepts)
    assert "left" in library and "nowhere" not in library


def test_parse_gives_spans_and_grounded_terms(scene, library):
    program = srem.parse(INSTRUCTION, scene, library)
    (predicate,) = program.predicates
    start, end = predicate["subject"]["span"]
    assert INSTRUCTION[start:end] == "the red cube"
    assert program.terms == [{"concept": "left", "subjects": ["o1"], "references": ["o3"]}]
    assert program.movable == ["o1"]
    assert srem.parse(INSTRUCTION, library=library).terms is None


def test_parse_error_has_span_and_suggestions(scene, library):
    text = "put the red cube lfet of the blue bowl"
    with pytest.raises(srem.ParseError) as caught:
        srem.parse(text, scene, library)
    err = caught.value
    assert err.kind == "parse"
    start, end = err.span
    assert text[start:end].startswith("lfet")
    assert any(s.startswith("left") for s in err.suggestions)


def test_grounding_error_suggests_the_scene_spelling(scene, library):
    text = "put the red cueb left of the blue bowl"
    with pytest.raises(srem.GroundingError) as caught:
        srem.plan(scene, text, library)
    err = caught.value
    assert isinstance(err, srem.SremError) and err.kind == "grounding"
    start, end = err.span
    assert text[start:end] == "the red cueb"
    assert "the red cube" in err.suggestions


def test_limit_error_names_the_limit(scene, library):
    with pytest.raises(srem.LimitError) as caught:
        srem.plan(scene, INSTRUCTION, library, steps=100_000, chains=64, frames=True)
    assert caught.value.kind == "limit"
    assert "MAX_TRAJECTORY_VALUES" in caught.value.message


def test_plan_goal_satisfies_its_verdicts(left_plan, scene):
    plan = left_plan
    assert plan.verdicts and all(v.satisfied for v in plan.verdicts) and plan.all_satisfied
    (verdict,) = plan.verdicts
    assert (verdict.concept, verdict.subjects, verdict.references) == ("left", ["o1"], ["o3"])
    assert verdict.worst_energy < verdict.threshold
    assert plan.moved == ["o1"]
    (action,) = plan.actions
    goal = dict(plan.goal)
    assert action.pick == "o1" and action.position == goal["o1"]
    assert [o.id for o in plan.goal_scene.objects] == [o.id for o in scene.objects]
    assert plan.goal_scene.object("o1").position == goal["o1"]
    # The goal is judged again by the library through parse's grounding: "left of" now holds.
    assert json.loads(plan.to_json())["terms"][0]["satisfied"] is True


def test_plan_is_deterministic_for_a_seed(scene, library, left_plan):
    again = srem.plan(scene, INSTRUCTION, library, frames=True)
    assert again.goal == left_plan.goal
    assert np.array_equal(again.trajectory, left_plan.trajectory)


def test_frames_are_contiguous_arrays(left_plan, scene):
    traj, energies, totals = left_plan.trajectory, left_plan.energies, left_plan.totals
    n_frames = traj.shape[0]
    assert n_frames >= 2
    assert traj.shape == (n_frames, len(scene), 2) and traj.dtype == np.float64
    assert energies.shape == (n_frames, 1) and energies.dtype == np.float64
    assert totals.shape == (n_frames,) and totals.dtype == np.float64
    for a in (traj, energies, totals):
        assert a.flags["C_CONTIGUOUS"] and a.flags["OWNDATA"] is not None
    # The objects that do not move stay where the scene has them at every step.
    start = np.array([o.position[:2] for o in scene.objects])
    still = [i for i, o in enumerate(scene.objects) if o.id not in left_plan.moved]
    assert np.allclose(traj[:, still, :], start[still])
    assert srem.plan(scene, INSTRUCTION).trajectory is None


def test_landscape_arrays(left_plan, scene):
    land = srem.landscape(left_plan, "o1", grid=32)
    assert land.energy.shape == (32, 32) and land.energy.dtype == np.float32
    assert land.grad.shape == (32, 32, 2) and land.grad.dtype == np.float32
    assert land.x_range == tuple(scene.workspace["x"]) and land.y_range == tuple(scene.workspace["y"])
    assert np.isfinite(land.energy).all()
    # The energy is lowest where "left of the bowl" holds: the cell under the goal is below the median.
    x, y, _ = dict(left_plan.goal)["o1"]
    row = int((x - land.x_range[0]) / (land.x_range[1] - land.x_range[0]) * 32)
    col = int((y - land.y_range[0]) / (land.y_range[1] - land.y_range[0]) * 32)
    assert land.energy[row, col] < np.median(land.energy)
    with pytest.raises(srem.SremError):
        srem.landscape(left_plan, "o99")


def test_execute_sim_open_loop_places_the_cube(left_plan, scene):
    execution = srem.execute_sim(left_plan, loop="open", frames=True)
    assert execution.loop == "open" and execution.rounds == 1
    assert execution.outcomes == ["placed"]
    gx, gy, _ = dict(left_plan.goal)["o1"]
    x, y, _ = execution.final_scene.object("o1").position
    assert np.hypot(x - gx, y - gy) < 0.01
    frames = execution.frames
    n = len(frames.time_s)
    assert n > 10 and np.all(np.diff(frames.time_s) > 0)
    assert frames.joints.shape == (n, 6)
    assert frames.positions.shape == (n, len(scene), 3)
    assert frames.rotations_xyzw.shape == (n, len(scene), 4)
    assert frames.links.shape == (n, len(frames.link_names), 2, 3)
    assert "o1" in frames.held
    assert execution.report["loop"] == "open"
    with pytest.raises(srem.SremError):
        srem.execute_sim(left_plan, loop="sideways")


@pytest.fixture
def ctrl_c_raises():
    """SIGINT raising KeyboardInterrupt, as in an interactive Python: a process started in the
    background (as CI may start the tests) inherits SIGINT ignored, and then Python installs no
    handler and `_thread.interrupt_main` does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_stops_an_execution(scene, library, ctrl_c_raises):
    # Nine pick-and-places, so the execution far outlasts the Ctrl-C plus the 50 ms between looks
    # for it: one pick-and-place may finish first, and then the pending KeyboardInterrupt is raised
    # after the call returns, which the time taken tells apart from an execution that stopped.
    circle = srem.plan(scene, "arrange all objects in a circle", library)
    start = time.perf_counter()
    srem.execute_sim(circle, loop="closed")
    uninterrupted_s = time.perf_counter() - start
    assert uninterrupted_s > 0.2, f"the execution takes {uninterrupted_s:.3f} s: too short to interrupt"
    timer = threading.Timer(0.01, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        srem.execute_sim(circle, loop="closed")
    interrupted_s = time.perf_counter() - start
    timer.join()
    assert interrupted_s < 0.5 * uninterrupted_s, (
        f"interrupted after {interrupted_s:.3f} s of {uninterrupted_s:.3f} s: the execution ran to its end"
    )


def test_perceive_what_the_simulated_camera_sees(scene):
    rgb, depth, camera = srem.render(scene, view="top")
    assert rgb.shape == (480, 640, 3) and rgb.dtype == np.uint8
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    assert camera.size_px == (640, 480)
    seen = srem.perceive(rgb, depth, camera)
    assert len(seen) == len(scene)
    assert sorted(o.color for o in seen.objects) == sorted(o.color for o in scene.objects)
    with pytest.raises(srem.SremError):
        srem.perceive(rgb[:100], depth, camera)


def test_train_reports_progress_and_joins_the_library(root, library):
    reports = []
    trained = srem.train(root / "scenes/examples/left.examples.json", library, steps=3, progress=reports.append)
    assert [r["step"] for r in reports] == [1, 2, 3]
    assert all(r["n_steps"] == 3 for r in reports)
    assert trained.name == "left" and trained.card["kind"] == "relation"
    assert [c.name for c in trained.library.concepts].count("left") == 1


def test_train_is_cancelled_by_its_callback(root, library):
    with pytest.raises(srem.SremError):
        srem.train(root / "scenes/examples/left.examples.json", library, steps=50, progress=lambda r: r["step"] < 2)


def test_a_callback_exception_is_raised_as_it_was(root, library):
    def fail(report):
        raise ValueError("from the callback")

    with pytest.raises(ValueError, match="from the callback"):
        srem.train(root / "scenes/examples/left.examples.json", library, steps=5, progress=fail)


def test_the_gil_is_released_while_a_plan_samples(scene, library):
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    time.sleep(0.05)
    start = time.perf_counter()
    srem.plan(scene, INSTRUCTION, library, steps=2000, chains=64)
    end = time.perf_counter()
    done.set()
    thread.join()
    during = [t for t in ticks if start < t < end]
    # Held, the GIL would let the other thread tick only around the call's two ends; released, it
    # ticks about once a millisecond throughout (at least a fifth of that on a loaded machine).
    assert end - start > 0.2
    assert len(during) > 0.2 * (end - start) / 0.001


def test_ctrl_c_stops_a_plan(scene, library, ctrl_c_raises):
    # 100 000 steps of 64 chains sample for about 20 s; Ctrl-C after 0.2 s ends it within the
    # planner's next look at should_stop (the signal is looked for every 50 ms).
    timer = threading.Timer(0.2, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        srem.plan(scene, INSTRUCTION, library, steps=100_000, chains=64)
    assert time.perf_counter() - start < 2.0
