//! `srem plan --execute sim` and `srem bench run --execute sim`: a plan carried out on the simulated
//! UR5e gives docs/formats.md's `execution` object, the same hash twice, and benchmark figures
//! scored on what the arm left on the table.

use std::process::ExitCode;

use srem_eval::{Episodes, Executor as _, Phrasing, Split, Suite, evaluate_executed};
use srem_plan::{SamplerSettings, Scene};

fn default_scene() -> Scene {
    srem::files::default_scene().unwrap()
}

fn library() -> srem_plan::Library {
    srem::library_files::shipped_library().unwrap()
}

/// The planner with the sampler's default settings.
fn default_planner(library: &srem_plan::Library) -> srem_plan::EbmPlanner {
    srem_plan::EbmPlanner::new(library.clone(), SamplerSettings::default())
}

/// The benchmark's simulated executor with the paper's closed-loop settings.
fn sim_executor(loop_kind: srem_execute::Loop, perception: srem_execute::Perception) -> srem_execute::SimExecutor {
    srem_execute::SimExecutor {
        loop_kind,
        closed_loop: srem_execute::ClosedLoop::PAPER,
        perception,
    }
}

/// The first `n_episodes` canonical episodes of `suite` on the seen-colours split.
fn seen_episodes(suite: Suite, n_episodes: usize) -> Episodes {
    Episodes {
        suite,
        split: Split::SeenColors,
        n_episodes,
        seed: 0,
        phrasing: Phrasing::Canonical,
    }
}

fn name(scene: &Scene, i: usize) -> String {
    format!("{} {}", scene.objects[i].color, scene.objects[i].category)
}

/// Plans `instruction` on `scene` and executes it; the plan and the `execution` object as JSON.
fn plan_and_execute(scene: &Scene, instruction: &str) -> (srem_plan::Plan, serde_json::Value) {
    let settings = SamplerSettings {
        seed: 3,
        ..SamplerSettings::default()
    };
    let planned = srem::plan(scene, instruction, library(), settings).unwrap();
    let goal = planned.plan.goal.applied_to(scene);
    let request = srem_execute::ExecuteRequest {
        truth: scene,
        seen: scene,
        perception: srem_execute::Perception::State,
        actions: &planned.plan.actions,
        loop_kind: srem_execute::Loop::Open,
        closed_loop: srem_execute::ClosedLoop::PAPER,
        goal: &goal,
        terms: None,
    };
    let output = srem_execute::execute_sim(&request, None, 1).unwrap();
    (planned.plan, serde_json::to_value(&output).unwrap())
}

#[test]
fn an_executed_plan_reports_the_contracts_execution_object() {
    let scene = default_scene();
    let instruction = format!("put the {} right of the {}", name(&scene, 0), name(&scene, 3));
    let (plan, execution) = plan_and_execute(&scene, &instruction);
    assert!(!plan.actions.is_empty(), "{instruction}: nothing to carry out");
    assert_eq!(execution["backend"], "sim");
    assert_eq!(execution["loop"], "open");
    assert_eq!(execution["perception"], "state");
    assert_eq!(execution["rounds"], 1);
    let actions = execution["actions"].as_array().unwrap();
    assert_eq!(actions.len(), plan.actions.len());
    for (report, action) in actions.iter().zip(&plan.actions) {
        assert_eq!(report["pick"], action.pick.as_str());
        assert_eq!(report["round"], 1);
        assert_eq!(report["outcome"], "placed", "{report}");
        assert!(report["error_xy_m"].as_f64().unwrap() < 0.01, "{report}");
        assert!(report["sim_s"].as_f64().unwrap() > 0.0);
        assert!(report["target"]["position"].as_array().is_some_and(|p| p.len() == 3));
    }
    // `final` names every object; the moved ones rest where the plan's goal put them.
    let final_objects = execution["final"].as_array().unwrap();
    assert_eq!(final_objects.len(), scene.objects.len());
    for pose in &plan.goal.objects {
        let state = final_objects.iter().find(|o| o["id"] == pose.id.as_str()).unwrap();
        assert_eq!(state["on_table"], true, "{state}");
        let p = state["position"].as_array().unwrap();
        let error_m = (p[0].as_f64().unwrap() - pose.position[0]).hypot(p[1].as_f64().unwrap() - pose.position[1]);
        assert!(error_m < 0.01, "{} rests {error_m} m from its goal", pose.id);
    }
    // `scene` is a valid version-1 scene, ready to plan from again.
    let again = Scene::from_value(&execution["scene"], "execution.scene").unwrap();
    assert_eq!(again.objects.len(), scene.objects.len());
    let hash = execution["state_hash"].as_str().unwrap();
    assert!(
        hash.len() == 16 && hash.chars().all(|c| c.is_ascii_hexdigit()),
        "{hash}"
    );
}

#[test]
fn the_same_plan_executed_twice_gives_the_same_state_hash() {
    let scene = default_scene();
    let instruction = format!("put the {} behind the {}", name(&scene, 1), name(&scene, 4));
    let (_, first) = plan_and_execute(&scene, &instruction);
    let (_, second) = plan_and_execute(&scene, &instruction);
    assert_eq!(first["state_hash"], second["state_hash"]);
    assert_eq!(first["final"], second["final"]);
}

#[test]
fn the_command_refuses_what_it_cannot_execute() {
    let scene_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.scene.json");
    let scene_path = scene_path.to_str().unwrap();
    let scene = default_scene();
    let instruction = format!("put the {} left of the {}", name(&scene, 0), name(&scene, 3));
    let run = |extra: &[&str]| {
        let mut args = vec!["srem", "plan", "--scene", scene_path, "--instruction", &instruction];
        args.extend_from_slice(extra);
        srem::cli::main_from(args)
    };
    // A backend that is not the simulator: real arms are never reached from `srem plan`.
    assert_ne!(run(&["--execute", "ur5e"]), ExitCode::SUCCESS);
    assert_ne!(run(&["--execute", "sim", "--loop", "sometimes"]), ExitCode::SUCCESS);
    assert_ne!(run(&["--execute", "sim", "--perception", "psychic"]), ExitCode::SUCCESS);
    // `--loop` means nothing without `--execute`.
    assert_ne!(run(&["--loop", "open"]), ExitCode::SUCCESS);
    assert_eq!(run(&["--execute", "sim", "--json"]), ExitCode::SUCCESS);
}

#[test]
fn executed_benchmark_episodes_are_scored_on_what_the_arm_left() {
    let library = library();
    let planner = default_planner(&library);
    let episodes = seen_episodes(Suite::CompOneStep, 4);
    let open = sim_executor(srem_execute::Loop::Open, srem_execute::Perception::State);
    let (planned, executed) = evaluate_executed(&episodes, &planner, &library, &open).unwrap();
    assert_eq!(executed.backend, "sim");
    assert_eq!(executed.execute_failures, 0);
    assert!(executed.actions_per_episode >= 1.0, "{executed:?}");
    assert!(
        executed.sim_s_per_episode > 1.0 && executed.steps_per_s > 0.0,
        "{executed:?}"
    );
    // Relations are judged by the oracle on the physics' final poses: with every object placed
    // within a centimetre, what held in the plan holds on the table.
    assert!(executed.goal_reached >= 75.0, "{executed:?}");
    assert!(executed.tp >= planned.tp - 25.0, "{planned:?} {executed:?}");
}

#[test]
fn an_object_the_arm_knocked_off_the_table_fails_its_relations() {
    // An executor that sweeps everything off the table: the planned layouts satisfied their
    // relations, the executed ones cannot.
    struct OffTheEdge;
    impl srem_eval::Executor for OffTheEdge {
        fn name(&self) -> &str {
            "off-the-edge"
        }
        fn execute(
            &self,
            _before: &Scene,
            after: &Scene,
            _terms: Option<&srem_eval::GoalTerms>,
        ) -> Result<srem_eval::Executed, String> {
            let mut scene = after.clone();
            for o in &mut scene.objects {
                o.position[0] -= 2.0;
            }
            Ok(srem_eval::Executed {
                off_table: scene.objects.iter().map(|o| o.id.clone()).collect(),
                scene,
                goal_reached: false,
                n_actions: 1,
                n_retry_actions: 0,
                n_rounds: 1,
                first_check: None,
                sim_s: 1.0,
                n_steps: 240,
            })
        }
    }
    let library = library();
    let planner = srem_eval::SequentialPlanner;
    let episodes = seen_episodes(Suite::CompOneStep, 3);
    assert_eq!(OffTheEdge.name(), "off-the-edge");
    let (planned, executed) = evaluate_executed(&episodes, &planner, &library, &OffTheEdge).unwrap();
    assert!(planned.tp > 0.0, "{planned:?}");
    assert_eq!(executed.tp, 0.0, "{planned:?} {executed:?}");
    assert!(executed.robot_failures > 0.0, "{executed:?}");
    assert_eq!(executed.goal_reached, 0.0);
}

/// Runs `actions` on `truth` in the closed loop (the paper's settings) that looks with the
/// renderer, `seen` being what the plan was made on and `goal` where the objects belong; no terms.
fn closed_loop_on_render(
    truth: &Scene,
    seen: &Scene,
    actions: &[srem_plan::PickPlace],
    goal: &Scene,
) -> srem_execute::ExecutionOutput {
    let request = srem_execute::ExecuteRequest {
        truth,
        seen,
        perception: srem_execute::Perception::Render,
        actions,
        loop_kind: srem_execute::Loop::Closed,
        closed_loop: srem_execute::ClosedLoop::PAPER,
        goal,
        terms: None,
    };
    srem_execute::execute_sim(&request, None, 1).unwrap()
}

#[test]
fn a_plan_made_on_what_the_camera_sees_moves_the_true_object() {
    let truth = default_scene();
    let instruction = format!("put the {} right of the {}", name(&truth, 0), name(&truth, 3));
    let perceived = srem_execute::perceive_rendered(&truth).unwrap();
    // Every object of the default scene is seen, and matched to itself.
    assert_eq!(perceived.scene.objects.len(), truth.objects.len());
    let mut ids: Vec<String> = perceived.true_ids.iter().flatten().cloned().collect();
    ids.sort();
    let mut want: Vec<String> = truth.objects.iter().map(|o| o.id.clone()).collect();
    want.sort();
    assert_eq!(ids, want);
    let planned = srem::plan(&perceived.scene, &instruction, library(), SamplerSettings::default()).unwrap();
    let actions = perceived.true_actions(&planned.plan.actions).unwrap();
    assert_eq!(actions.len(), 1);
    assert_eq!(
        actions[0].pick, truth.objects[0].id,
        "the perceived subject is the true one"
    );
    let seen = perceived.with_true_ids();
    let goal = perceived.to_true_ids(&planned.plan.goal.applied_to(&perceived.scene));
    let output = closed_loop_on_render(&truth, &seen, &actions, &goal);
    let value = serde_json::to_value(&output).unwrap();
    assert_eq!(value["perception"], "render");
    assert_eq!(value["loop"], "closed");
    // Placed at the first try: nothing missed its goal, no second round.
    assert_eq!(value["rounds"], 1);
    assert_eq!(value["actions"][0]["outcome"], "placed", "{}", value["actions"][0]);
    // An action on something the camera saw but that matches no true object is refused.
    let mut ghost = perceived;
    ghost.true_ids[0] = None;
    let mut on_ghost = actions.clone();
    on_ghost[0].pick = ghost.scene.objects[0].id.clone();
    assert!(ghost.true_actions(&on_ghost).is_err());
}

#[test]
fn the_closed_loop_retries_an_object_that_missed_its_goal_at_most_twice() {
    // A cube whose goal hangs half over a cylinder's edge falls off every time it is put there.
    let scene = Scene::from_json(
        r#"{ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] }, "objects": [
            { "id": "cube", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.04], "position": [0.5, -0.1, 0.02], "yaw": 0.0 },
            { "id": "cyl", "category": "cylinder", "color": "blue", "size": [0.08, 0.08, 0.04], "position": [0.5, 0.1, 0.02], "yaw": 0.0 } ] }"#,
    )
    .unwrap();
    let place = srem_plan::Place {
        position: [0.5, 0.1 + 0.045, 0.06],
        yaw: 0.0,
    };
    let actions = [srem_plan::PickPlace {
        pick: "cube".into(),
        place: place.clone(),
        temporary: false,
    }];
    let mut goal = scene.clone();
    goal.objects[0].position = place.position;
    let run = |loop_kind| {
        let request = srem_execute::ExecuteRequest {
            truth: &scene,
            seen: &scene,
            perception: srem_execute::Perception::State,
            actions: &actions,
            loop_kind,
            closed_loop: srem_execute::ClosedLoop::PAPER,
            goal: &goal,
            terms: None,
        };
        serde_json::to_value(srem_execute::execute_sim(&request, None, 1).unwrap()).unwrap()
    };
    let open = run(srem_execute::Loop::Open);
    assert_eq!(open["rounds"], 1);
    assert_eq!(open["actions"].as_array().unwrap().len(), 1);
    let closed = run(srem_execute::Loop::Closed);
    assert_eq!(closed["loop"], "closed");
    assert_eq!(closed["rounds"], 3, "{}", closed["actions"]);
    let rounds: Vec<u64> = closed["actions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["round"].as_u64().unwrap())
        .collect();
    assert_eq!(rounds, [1, 2, 3]);
    for a in closed["actions"].as_array().unwrap() {
        assert_eq!(a["pick"], "cube");
        assert_ne!(a["outcome"], "placed", "{a}");
    }
    // The loop looked after rounds 1 and 2 (the third round's actions were its last), and each
    // time judged the cube off its goal; each look keeps the true states it saw.
    let checks = closed["checks"].as_array().unwrap();
    let after: Vec<u64> = checks.iter().map(|c| c["after_round"].as_u64().unwrap()).collect();
    assert_eq!(after, [1, 2]);
    for c in checks {
        assert_eq!(c["missed"], serde_json::json!(["cube"]), "{c}");
        assert_eq!(c["objects"].as_array().unwrap().len(), 2);
    }
    assert!(open.get("checks").is_none(), "an open loop does not look");
}

#[test]
fn the_closed_loop_keeps_look_alikes_apart_by_where_the_arm_put_them() {
    // Two red cubes that look the same: the one that moves ends far from where it stood, nearer
    // where the other stands; the loop must not take the other for it.
    let truth = Scene::from_json(
        r#"{ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] }, "objects": [
            { "id": "a", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.02], "position": [0.45, -0.20, 0.01], "yaw": 0.0 },
            { "id": "b", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.02], "position": [0.45, -0.08, 0.01], "yaw": 0.0 } ] }"#,
    )
    .unwrap();
    let perceived = srem_execute::perceive_rendered(&truth).unwrap();
    let seen = perceived.with_true_ids();
    assert_eq!(seen.objects.len(), 2, "{seen:?}");
    let mut goal = truth.clone();
    goal.objects[0].position = [0.55, 0.25, 0.01];
    let actions = [srem_plan::PickPlace {
        pick: "a".into(),
        place: srem_plan::Place {
            position: goal.objects[0].position,
            yaw: 0.0,
        },
        temporary: false,
    }];
    let output = closed_loop_on_render(&truth, &seen, &actions, &goal);
    assert_eq!(output.execution.actions[0].outcome, srem_sim::Outcome::Placed);
    assert_eq!(output.rounds, 1, "{:?}", output.checks);
    let check = &output.checks[0];
    assert!(!check.failure_detected(), "{check:?}");
    assert!(check.missed.is_empty() && check.not_seen.is_empty());
}

#[test]
fn benchmark_episodes_grounded_on_the_rendered_view_move_the_true_objects() {
    let library = library();
    let planner = default_planner(&library);
    let episodes = seen_episodes(Suite::CompGroup, 3);
    let executor = sim_executor(srem_execute::Loop::Closed, srem_execute::Perception::Render);
    let camera = srem_execute::RenderPerceiver;
    let (planned, executed) =
        srem_eval::evaluate_seen(&episodes, &planner, &library, &executor, Some(&camera)).unwrap();
    assert_eq!(executed.perceive_failures, 0);
    // The camera's scene grounds every phrase on the objects the scene file names.
    assert_eq!(executed.grounding_accuracy, Some(100.0), "{executed:?}");
    // The goal planned on what was seen, carried back to the true objects, holds on the table.
    assert!(
        planned.tp >= 90.0 && executed.tp >= planned.tp - 10.0,
        "{planned:?} {executed:?}"
    );
    // The loop's failure detector judged each episode at its first look.
    let detection = executed.failure_detection.expect("a closed loop looks");
    assert_eq!(detection.n_episodes(), 3, "{detection:?}");
    assert!(executed.rounds_per_episode >= 1.0);
}

/// A red cube to be put left of a blue cylinder (smaller y), its goal at y = −0.1, and the
/// closed loop of one action that puts it at `put_y` instead, judged with the instruction's terms
/// or by its goal box alone.
fn cube_left_of_cylinder_put_at(put_y: f64, with_terms: bool) -> serde_json::Value {
    let scene = Scene::from_json(
        r#"{ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] }, "objects": [
            { "id": "cube", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.04], "position": [0.4, 0.3, 0.02], "yaw": 0.0 },
            { "id": "cyl", "category": "cylinder", "color": "blue", "size": [0.08, 0.08, 0.04], "position": [0.5, 0.1, 0.02], "yaw": 0.0 } ] }"#,
    )
    .unwrap();
    let mut goal = scene.clone();
    goal.objects[0].position = [0.5, -0.1, 0.02];
    let terms = srem_plan::Goal::new(vec![srem_plan::Term::Relation {
        concept: "left".into(),
        subjects: vec![0],
        references: vec![1],
    }]);
    let models = srem_plan::term_models(&library(), &scene, &terms).unwrap();
    let actions = [srem_plan::PickPlace {
        pick: "cube".into(),
        place: srem_plan::Place {
            position: [0.5, put_y, 0.02],
            yaw: 0.0,
        },
        temporary: false,
    }];
    let request = srem_execute::ExecuteRequest {
        truth: &scene,
        seen: &scene,
        perception: srem_execute::Perception::State,
        actions: &actions,
        loop_kind: srem_execute::Loop::Closed,
        closed_loop: srem_execute::ClosedLoop::PAPER,
        goal: &goal,
        terms: with_terms.then_some(srem_execute::GoalTerms {
            goal: &terms,
            models: &models,
        }),
    };
    serde_json::to_value(srem_execute::execute_sim(&request, None, 1).unwrap()).unwrap()
}

#[test]
fn issue_15_an_object_off_its_goal_box_whose_terms_hold_is_done() {
    // Put left of the cylinder, 10 cm past its goal box: the instruction holds.
    let judged = cube_left_of_cylinder_put_at(-0.2, true);
    assert_eq!(judged["actions"][0]["outcome"], "placed", "{}", judged["actions"]);
    assert_eq!(judged["rounds"], 1, "{}", judged["checks"]);
    let check = &judged["checks"][0];
    assert_eq!(check["failed"], false, "{check}");
    assert_eq!(check["missed"], serde_json::json!([]));
    assert_eq!(check["terms"][0]["concept"], "left");
    assert_eq!(check["terms"][0]["held_on_plan"], true, "{check}");
    assert_eq!(check["terms"][0]["holds"], true, "{check}");
    // By its goal box alone, the same look is a failure and the cube goes to its goal.
    let by_box = cube_left_of_cylinder_put_at(-0.2, false);
    let check = &by_box["checks"][0];
    assert_eq!(check["failed"], true, "{check}");
    assert_eq!(check["missed"], serde_json::json!(["cube"]));
    assert!(check.get("terms").is_none(), "{check}");
    assert_eq!(by_box["rounds"], 2);
}

#[test]
fn issue_15_a_broken_term_fails_the_round_and_its_object_goes_to_its_goal() {
    // Put right of the cylinder: the term is broken; the retry puts the cube at its goal, where
    // the next look finds the term holding.
    let judged = cube_left_of_cylinder_put_at(0.3, true);
    let checks = judged["checks"].as_array().unwrap();
    assert_eq!(checks[0]["failed"], true, "{}", checks[0]);
    assert_eq!(checks[0]["terms"][0]["holds"], false, "{}", checks[0]);
    assert!(checks[0]["terms"][0]["worst_energy"].as_f64().is_some());
    assert_eq!(checks[0]["missed"], serde_json::json!(["cube"]));
    assert_eq!(judged["rounds"], 2, "{}", judged["actions"]);
    assert_eq!(judged["actions"][1]["outcome"], "placed", "{}", judged["actions"]);
    assert_eq!(checks.len(), 2);
    assert_eq!(checks[1]["failed"], false, "{}", checks[1]);
    assert_eq!(checks[1]["terms"][0]["holds"], true, "{}", checks[1]);
}
