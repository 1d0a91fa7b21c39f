//! Saves that survive a kill: `srem train`, and `srem serve` while it saves what a tab taught or a
//! touched calibration, are killed (SIGKILL) at random moments, most of them while they write, and
//! after every kill the library and `arm.toml` must load and hold one whole version (a card with
//! the weights of its own run, never the card of one run beside the weights of another; the old
//! calibration or the new one), with nothing left behind that the next run trips on.
//! `SREM_KILLS` sets the number of kills (CI: the default).
//!
//! The process killed is this test binary itself, started again to run only [`kill_child`], which
//! runs the command the parent names in `SREM_KILL_CHILD`: a real process, as a user's is.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::SeedableRng as _;
use srem_eval::NovelConcept;
use srem_plan::ConceptCard;

/// Kills in CI's run; the note's figure is `SREM_KILLS=500`.
const DEFAULT_KILLS: usize = 24;
/// `SREM_KILLS` (or [`DEFAULT_KILLS`]) shared out: a test whose runs take about `share` times as
/// long as a training run's kills that many times fewer.
fn kills_per_test(share: usize) -> usize {
    let kills: usize = std::env::var("SREM_KILLS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(DEFAULT_KILLS);
    kills.div_ceil(share)
}

/// Optimiser steps of each run: enough that the weights of two seeds differ, few enough that a run
/// takes about a second.
const STEPS: &str = "40";

/// Runs the command the parent named (arguments separated by newlines), as `srem` would.
#[test]
#[ignore = "started by the kill tests as the process they kill"]
fn kill_child() {
    let Ok(args) = std::env::var("SREM_KILL_CHILD") else {
        return;
    };
    let code = srem::cli::main_from(std::iter::once("srem").chain(args.split('\n')));
    assert_eq!(code, std::process::ExitCode::SUCCESS, "srem {args:?}");
}

/// Starts `srem ARGS` as a child process (this binary, running only `kill_child`).
pub(crate) fn spawn_srem(args: &[&str]) -> std::process::Child {
    Command::new(std::env::current_exe().expect("test binary"))
        .args([
            "kill_saves::kill_child",
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env("SREM_KILL_CHILD", args.join("\n"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn the test binary")
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("srem-it-kill-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn train_args<'a>(examples: &'a str, library: &'a str, seed: &'a str) -> Vec<&'a str> {
    vec![
        "train",
        "--examples",
        examples,
        "--library",
        library,
        "--seed",
        seed,
        "--steps",
        STEPS,
    ]
}

/// Kills `child` (SIGKILL) at a random moment: three times in four while it writes the library (a
/// random few milliseconds after its first temporary file appears in `library`), otherwise at a
/// random moment of a run that takes about `run_time`.
fn kill_at_random(mut child: std::process::Child, library: &Path, rng: &mut impl rand::Rng, run_time: Duration) {
    if rng.random_bool(0.75) {
        let started = Instant::now();
        let writing = |name: &String| name.ends_with(".tmp") || name.ends_with(".next.net") || name == "renaming.json";
        while !names_in(library).iter().any(writing) {
            let over = matches!(child.try_wait(), Ok(Some(_))) || started.elapsed() > run_time * 4;
            if over {
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        std::thread::sleep(Duration::from_micros(rng.random_range(0..30_000)));
    } else {
        std::thread::sleep(run_time.mul_f64(rng.random_range(0.0..1.05)));
    }
    child.kill().ok();
    child.wait().expect("wait");
}

/// One version of the concept: its weights and the card's figures that come from them.
#[derive(Debug, Clone, PartialEq)]
struct Version {
    weights: Vec<u8>,
    threshold: Option<f32>,
}

/// The concept `near` as the library in `dir` holds it: its card and the weights the card names.
fn version_in(dir: &Path) -> Version {
    let text = std::fs::read_to_string(dir.join("near.card.json")).expect("near's card");
    let card = ConceptCard::from_json(&text).expect("near's card parses");
    let weights_name = card.weights.expect("near's card names its weights");
    let weights = std::fs::read(dir.join(&weights_name)).expect("the weights the card names");
    Version {
        weights,
        threshold: card.threshold,
    }
}

/// The file names of a folder.
fn names_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect()
}

/// Trains `near` into `library` with `seed` to the end, and returns the run's version and time.
fn train_whole(examples: &str, library: &Path, seed: &str) -> (Version, Duration) {
    let started = Instant::now();
    let status = spawn_srem(&train_args(examples, library.to_str().expect("utf-8"), seed))
        .wait()
        .expect("wait");
    assert!(status.success(), "a whole `srem train` run succeeds");
    (version_in(library), started.elapsed())
}

#[test]
fn a_library_killed_while_training_holds_one_whole_version_of_every_concept() {
    let kills = kills_per_test(1);
    let dir = temp_dir("train");
    let examples = dir.join("near.examples.json");
    let set = srem::teach_bench::novel_examples(NovelConcept::Near, 0).expect("examples");
    std::fs::write(&examples, set.to_json()).expect("write examples");
    let examples = examples.to_str().expect("utf-8").to_string();

    // The two versions a kill may leave: each seed's whole run, in a folder of its own.
    let seeds = ["1", "2"];
    let mut versions = Vec::new();
    let mut run_time = Duration::ZERO;
    for seed in seeds {
        let (version, took) = train_whole(&examples, &dir.join(format!("whole-{seed}")), seed);
        versions.push(version);
        run_time = run_time.max(took);
    }
    assert_ne!(versions[0], versions[1], "two seeds train two different versions");

    let library = dir.join("library");
    train_whole(&examples, &library, seeds[0]);
    let expected_files = names_in(&library);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let (mut changed, mut kept) = (0, 0);
    for kill in 0..kills {
        let before = version_in(&library);
        let seed = seeds[(kill + 1) % 2];
        let child = spawn_srem(&train_args(&examples, library.to_str().expect("utf-8"), seed));
        kill_at_random(child, &library, &mut rng, run_time);

        // What the next start reads: the whole library loads, and `near` is one whole version.
        srem::library_files::load_library(Some(&library))
            .unwrap_or_else(|e| panic!("kill {kill}: the library no longer loads: {e:#}"));
        let after = version_in(&library);
        assert!(
            versions.contains(&after),
            "kill {kill}: near's card and weights are of different runs"
        );
        if after == before {
            kept += 1
        } else {
            changed += 1
        }
        // Whatever a kill leaves beside the library's files is a hidden temporary file or the
        // staged weights, which no card names once the run is over.
        for name in names_in(&library).difference(&expected_files) {
            assert!(
                (name.starts_with('.') && name.ends_with(".tmp")) || name == "near.next.net",
                "kill {kill}: {name} is left in the library"
            );
        }
    }
    eprintln!("{kills} kills: {changed} left the new version, {kept} the old one");

    // A whole run after the kills cleans up what they left.
    let (version, _) = train_whole(&examples, &library, seeds[0]);
    assert_eq!(version, versions[0]);
    assert_eq!(names_in(&library), expected_files, "nothing is left behind");
    std::fs::remove_dir_all(&dir).ok();
}

/// The concepts a library folder holds, as its loader reads them, with the bytes of each one's
/// weights.
fn concepts_in(dir: &Path) -> Vec<(String, Vec<String>, Vec<u8>)> {
    srem::library_files::read_cards(dir)
        .unwrap_or_else(|e| panic!("the cards no longer read: {e:#}"))
        .into_iter()
        .map(|card| {
            let weights = card.weights.as_ref().map_or_else(Vec::new, |name| {
                std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}'s weights {name}: {e}", card.name))
            });
            (card.name, card.words, weights)
        })
        .collect()
}

#[test]
fn a_library_killed_while_renaming_holds_the_concept_under_one_name() {
    let kills = kills_per_test(1);
    let dir = temp_dir("rename");
    let library = dir.join("library");
    srem::library_files::ensure_library_dir(&library).expect("library folder");
    let library_arg = library.to_str().expect("utf-8").to_string();
    // `left` goes back and forth between two names, with new words each way.
    let names = [("left", "left of"), ("sinistral", "sinistral to")];
    let rename_args = |k: usize| {
        let (from, _) = names[k % 2];
        let (to, words) = names[(k + 1) % 2];
        [
            "concepts",
            "rename",
            from,
            to,
            "--words",
            words,
            "--library",
            &library_arg,
        ]
        .map(str::to_string)
    };
    let run = |k: usize| {
        let args = rename_args(k);
        spawn_srem(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };

    let original = concepts_in(&library);
    let weights_of_left = original.iter().find(|c| c.0 == "left").expect("left").2.clone();
    let started = Instant::now();
    assert!(run(0).wait().expect("wait").success(), "a whole rename succeeds");
    let run_time = started.elapsed();
    let renamed = concepts_in(&library);
    assert!(
        renamed
            .iter()
            .any(|c| c.0 == "sinistral" && c.1 == ["sinistral to"] && c.2 == weights_of_left)
    );
    let files_of = |state: usize| {
        let mut files = names_in(&library);
        let (name, _) = names[state % 2];
        let (other, _) = names[(state + 1) % 2];
        files.remove(&format!("{other}.card.json"));
        files.remove(&format!("{other}.net"));
        files.insert(format!("{name}.card.json"));
        files.insert(format!("{name}.net"));
        files
    };
    let expected_files = [files_of(0), files_of(1)];
    assert_eq!(names_in(&library), expected_files[1]);

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2027);
    let mut state = 1;
    let (mut changed, mut kept) = (0, 0);
    for kill in 0..kills {
        kill_at_random(run(state), &library, &mut rng, run_time);
        // What the next start reads: the library loads, with the concept under exactly one name.
        srem::library_files::load_library(Some(&library))
            .unwrap_or_else(|e| panic!("kill {kill}: the library no longer loads: {e:#}"));
        let concepts = concepts_in(&library);
        let held: Vec<_> = concepts.iter().filter(|c| names.iter().any(|n| n.0 == c.0)).collect();
        assert_eq!(held.len(), 1, "kill {kill}: the concept is under one name: {held:?}");
        let (name, words, weights) = held[0];
        let now = names.iter().position(|n| n.0 == name).expect("one of the two names");
        assert_eq!(
            words,
            &[names[now].1.to_string()],
            "kill {kill}: the card of {name} has its own words"
        );
        assert_eq!(weights, &weights_of_left, "kill {kill}: {name} keeps its network");
        let others = |c: &Vec<(String, Vec<String>, Vec<u8>)>| -> Vec<(String, Vec<String>, Vec<u8>)> {
            c.iter().filter(|c| names.iter().all(|n| n.0 != c.0)).cloned().collect()
        };
        assert_eq!(
            others(&concepts),
            others(&original),
            "kill {kill}: the other concepts are untouched"
        );
        // What a kill may leave beside the files of either state: a hidden temporary file, and
        // while the rename record is there, the other name's weights and card (which the loader
        // no longer reads once the new card is written).
        let files = names_in(&library);
        let recorded = files.contains("renaming.json");
        for name in files.difference(&expected_files[now]) {
            let other_name = names
                .iter()
                .any(|n| *name == format!("{}.net", n.0) || *name == format!("{}.card.json", n.0));
            let leftover = (name.starts_with('.') && name.ends_with(".tmp"))
                || name == "renaming.json"
                || (recorded && other_name);
            assert!(leftover, "kill {kill}: {name} is left in the library");
        }
        if now == state {
            kept += 1
        } else {
            changed += 1
        }
        state = now;
    }
    eprintln!("{kills} kills: {changed} left the new name, {kept} the old one");

    // A whole rename after the kills finishes what they left.
    assert!(
        run(state).wait().expect("wait").success(),
        "a whole rename succeeds after the kills"
    );
    assert_eq!(
        names_in(&library),
        expected_files[(state + 1) % 2],
        "nothing is left behind"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A free loopback port (bound, read and let go; the child binds it next).
pub(crate) fn free_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    listener.local_addr().expect("addr").port()
}

/// `srem serve` in a child process on a free loopback port, scenes in `dir`, with `extra`
/// arguments, and a tab connected to it once it answers.
async fn serve_child(dir: &Path, extra: &[&str]) -> (std::process::Child, crate::server::Client) {
    let port = free_port();
    let port_text = port.to_string();
    let scenes = dir.to_str().expect("utf-8");
    let mut args = vec!["serve", "--bind", "127.0.0.1", "--port", &port_text, "--scenes", scenes];
    args.extend_from_slice(extra);
    let child = spawn_srem(&args);
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    let started = Instant::now();
    while tokio::net::TcpStream::connect(addr).await.is_err() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "srem serve answers within 60 s"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let (client, _) = crate::server::Client::connect(addr).await;
    (child, client)
}

/// [`serve_child`] over the library folder `library` (created holding the shipped library).
async fn serve_library(dir: &Path, library: &Path) -> (std::process::Child, crate::server::Client) {
    srem::library_files::ensure_library_dir(library).expect("library folder");
    serve_child(dir, &["--library", library.to_str().expect("utf-8")]).await
}

/// The page's Train request for example set `k` (two sets, so two versions of `near`).
fn train_request(k: u64) -> serde_json::Value {
    serde_json::json!({ "type": "train", "id": 2, "examples": crate::server::near_examples(k), "steps": 30 })
}

/// What a server save may leave of `near`: its trained version and its example set's bytes.
fn server_state(library: &Path) -> (Version, Vec<u8>) {
    let examples = std::fs::read(library.join("near.examples.json")).expect("near's examples");
    (version_in(library), examples)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_killed_while_saving_what_a_tab_taught_keeps_each_concept_whole() {
    let kills = kills_per_test(2);
    let dir = temp_dir("serve");
    // The two states a kill may leave, each from a whole run in a folder of its own.
    let mut states = Vec::new();
    let mut run_time = Duration::ZERO;
    for k in 0..2 {
        let library = dir.join(format!("whole-{k}"));
        let (mut child, mut client) = serve_library(&dir, &library).await;
        let started = Instant::now();
        client.send(train_request(k)).await;
        let trained = client.recv_for(2, &["trained", "error"]).await;
        assert_eq!(trained["type"], "trained", "{trained}");
        run_time = run_time.max(started.elapsed());
        child.kill().ok();
        child.wait().expect("wait");
        states.push(server_state(&library));
    }
    assert_ne!(states[0].0, states[1].0, "two example sets train two versions");

    let library = dir.join("library");
    std::fs::create_dir_all(&library).expect("library folder");
    for entry in std::fs::read_dir(dir.join("whole-0")).expect("whole-0") {
        let path = entry.expect("entry").path();
        std::fs::copy(&path, library.join(path.file_name().expect("name"))).expect("copy");
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2027);
    for kill in 0..kills {
        let before = server_state(&library);
        let (child, mut client) = serve_library(&dir, &library).await;
        let k = (kill as u64 + 1) % 2;
        client.send(train_request(k)).await;
        // The tab stays open (a closed tab would cancel its training) until the server is gone.
        kill_at_random(child, &library, &mut rng, run_time);
        drop(client);

        srem::library_files::load_library(Some(&library))
            .unwrap_or_else(|e| panic!("kill {kill}: the library no longer loads: {e:#}"));
        let after = server_state(&library);
        // Old, new, or the new examples beside the old concept (the examples are saved first:
        // annotations not yet trained, as a tab that only saved them leaves them).
        let new = &states[k as usize];
        assert!(
            after == before || after == *new || (after.0 == before.0 && after.1 == new.1),
            "kill {kill}: near's card, weights and examples are not one save's"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The calibration points an `arm.toml` holds, if it loads.
fn calibration_in(path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    if !text.starts_with("# commissioned by hand\n") {
        return Err("the file lost its first line".into());
    }
    let config = srem_arm::config::ArmConfig::parse(&text).map_err(|e| e.to_string())?;
    Ok(config.calibration.points.iter().map(|p| p.base_m).collect())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_killed_while_saving_a_calibration_leaves_the_old_or_the_new_arm_toml() {
    use srem_arm::fake::{FakeUr, FakeUrConfig};
    let kills = kills_per_test(2);
    let dir = temp_dir("calibration");
    let scene = srem_plan::Scene::from_value(&crate::server::three_cubes(), "").expect("scene");
    // The fake arm stands where the config does not say (a guess: table = base), in this process;
    // each server, in a child process, connects to it on loopback.
    let truth = nalgebra::Isometry3::translation(0.012, -0.008, 0.0);
    let fake = FakeUr::start(FakeUrConfig::loopback(scene.clone(), truth))
        .await
        .expect("fake UR");
    let table = [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]];
    let guess: Vec<_> = table.iter().map(|p| (*p, *p)).collect();
    let path = dir.join("arm.toml");
    let text =
        srem_arm::config::loopback_config_text(fake.ports, &guess, srem_robot::HOME_JOINTS, &dir.join("audit.jsonl"));
    std::fs::write(&path, format!("# commissioned by hand\n{text}")).expect("arm.toml");

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2028);
    let (mut changed, mut kept) = (0, 0);
    for kill in 0..kills {
        let before = calibration_in(&path).expect("arm.toml loads");
        let (child, mut client) = serve_child(&dir, &["--arm", path.to_str().expect("utf-8")]).await;
        // Each round touches the marked points a few millimetres from the last round's, so every
        // save writes a calibration of its own.
        let jitter_m = 0.003 * (kill % 5) as f64;
        for (index, p) in table.iter().enumerate() {
            fake.freedrive(Some([p[0] + jitter_m, p[1], p[2]]));
            tokio::time::sleep(Duration::from_millis(150)).await;
            client
                .send(serde_json::json!({ "type": "arm_touch", "id": 10 + index, "index": index }))
                .await;
            let touched = client.recv_for(10 + index as u64, &["arm_calibration", "error"]).await;
            assert_eq!(touched["type"], "arm_calibration", "{touched}");
        }
        client
            .send(serde_json::json!({ "type": "arm_calibration_save", "id": 90 }))
            .await;
        // The save is one write of a few hundred bytes: a kill within its first milliseconds.
        tokio::time::sleep(Duration::from_micros(rand::Rng::random_range(&mut rng, 0..6_000))).await;
        let mut child = child;
        child.kill().ok();
        child.wait().expect("wait");
        drop(client);

        let after = calibration_in(&path).unwrap_or_else(|e| panic!("kill {kill}: arm.toml is broken: {e}"));
        let touched: Vec<[f64; 3]> = table
            .iter()
            .map(|p| {
                let base = truth * nalgebra::Point3::new(p[0] + jitter_m, p[1], p[2]);
                [base.x, base.y, base.z]
            })
            .collect();
        let is_new = after
            .iter()
            .zip(&touched)
            .all(|(a, t)| (0..3).all(|k| (a[k] - t[k]).abs() < 5e-4));
        assert!(
            after == before || is_new,
            "kill {kill}: arm.toml holds neither calibration: {after:?}"
        );
        if after == before {
            kept += 1
        } else {
            changed += 1
        }
        let left: Vec<_> = names_in(&dir)
            .into_iter()
            .filter(|n| !["arm.toml", "audit.jsonl"].contains(&n.as_str()) && !n.ends_with(".scene.json"))
            .collect();
        for name in left {
            assert!(
                name.starts_with(".arm.toml.") && name.ends_with(".tmp"),
                "kill {kill}: {name} is left"
            );
        }
    }
    eprintln!("{kills} kills of a calibration save: {changed} left the new one, {kept} the old one");
    fake.freedrive(None);
    std::fs::remove_dir_all(&dir).ok();
}
