//! One simulated tab of `srem bench soak`: what a person does with the page, at random moments,
//! with malformed messages mixed in, and what each request got (its time, and whether the answer
//! was the one expected).

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use crate::ws_client::{self, Socket};

/// Longest wait for any one answer (an execution at 8×, a training waiting its turn).
const ANSWER_WAIT: Duration = Duration::from_secs(180);

/// What a tab does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Kind {
    /// A benchmark generator's scene and its instruction.
    RandomScene,
    /// An object dragged a little.
    Edit,
    /// The instruction, as typed so far.
    Parse,
    /// A plan to the end.
    Plan,
    /// A long plan cancelled while it samples (the time is the cancel's).
    Cancel,
    /// A landscape of one object.
    Landscape,
    /// The last plan (made first when the scene has none) executed in the simulator at 8×,
    /// sometimes cancelled.
    Execute,
    /// A concept taught from examples, then removed.
    Teach,
    /// A plan recorded as `.rrd`.
    Record,
    /// The tab closed (sometimes mid-plan) and opened again.
    Reconnect,
    /// A message the server must refuse and stay up.
    Malformed,
}

impl Kind {
    /// Every kind with its weight in a tab's choice.
    const WEIGHTS: [(Kind, u32); 11] = [
        (Kind::RandomScene, 8),
        (Kind::Edit, 14),
        (Kind::Parse, 14),
        (Kind::Plan, 24),
        (Kind::Cancel, 5),
        (Kind::Landscape, 8),
        (Kind::Execute, 4),
        (Kind::Teach, 1),
        (Kind::Record, 2),
        (Kind::Reconnect, 4),
        (Kind::Malformed, 12),
    ];

    /// Its name in the report.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Kind::RandomScene => "random_scene",
            Kind::Edit => "edit",
            Kind::Parse => "parse",
            Kind::Plan => "plan",
            Kind::Cancel => "cancel",
            Kind::Landscape => "landscape",
            Kind::Execute => "execute",
            Kind::Teach => "teach",
            Kind::Record => "record",
            Kind::Reconnect => "reconnect",
            Kind::Malformed => "malformed",
        }
    }

    fn pick(rng: &mut ChaCha8Rng) -> Kind {
        let total: u32 = Kind::WEIGHTS.iter().map(|(_, w)| w).sum();
        let mut at = rng.random_range(0..total);
        for (kind, weight) in Kind::WEIGHTS {
            if at < weight {
                return kind;
            }
            at -= weight;
        }
        Kind::Plan
    }
}

/// What one request got.
#[derive(Debug, Clone)]
pub(crate) struct Outcome {
    /// What was asked.
    pub(crate) kind: Kind,
    /// From the request to its last answer.
    pub(crate) latency: Duration,
    /// `Ok(true)` when it was refused as it should be (a malformed message), `Ok(false)` when it
    /// was answered; `Err` says what came instead of the expected answer.
    pub(crate) result: Result<bool, String>,
}

/// One tab's state: its connection and what the page would hold.
struct Tab {
    addr: SocketAddr,
    socket: Socket,
    rng: ChaCha8Rng,
    name: String,
    next_id: u64,
    suites: Vec<String>,
    scene: Value,
    instruction: String,
    /// Whether the server holds a plan of this tab's scene (what `execute` carries out).
    has_plan: bool,
    /// The ids the last plan moves (the landscape's object).
    movable: Vec<String>,
    taught: u64,
}

/// Runs one tab until `until`, sending each request's outcome to `outcomes`.
pub(crate) async fn run(
    addr: SocketAddr,
    index: usize,
    seed: u64,
    think_s: (f64, f64),
    until: Instant,
    outcomes: tokio::sync::mpsc::UnboundedSender<Outcome>,
) -> anyhow::Result<()> {
    let (socket, welcome) = ws_client::connect(addr, ANSWER_WAIT).await?;
    let suites: Vec<String> = welcome["suites"]
        .as_array()
        .map(|s| s.iter().filter_map(|s| s.as_str().map(str::to_string)).collect())
        .unwrap_or_default();
    anyhow::ensure!(!suites.is_empty(), "the welcome lists no benchmark suites");
    let mut tab = Tab {
        addr,
        socket,
        rng: ChaCha8Rng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)),
        name: letters(index as u64),
        next_id: 1,
        suites,
        scene: welcome["scene"].clone(),
        instruction: String::new(),
        has_plan: false,
        movable: Vec::new(),
        taught: 0,
    };
    let first = tab.act(Kind::RandomScene).await;
    outcomes.send(first).ok();
    while Instant::now() < until {
        let think = Duration::from_secs_f64(tab.rng.random_range(think_s.0..=think_s.1));
        tokio::time::sleep(think.min(until.saturating_duration_since(Instant::now()))).await;
        if Instant::now() >= until {
            break;
        }
        let kind = Kind::pick(&mut tab.rng);
        let outcome = tab.act(kind).await;
        let failed = outcome.result.is_err();
        outcomes.send(outcome).ok();
        if failed {
            // What went wrong may have left the connection in any state: start again, as a
            // person reloading the page would.
            tab.reconnect().await.context("cannot reconnect after a failure")?;
        }
    }
    Ok(())
}

impl Tab {
    fn id(&mut self) -> u64 {
        self.next_id += 1;
        self.next_id
    }

    async fn act(&mut self, kind: Kind) -> Outcome {
        let started = Instant::now();
        let result = match kind {
            Kind::RandomScene => self.random_scene().await,
            Kind::Edit => self.edit().await,
            Kind::Parse => self.parse().await,
            Kind::Plan => self.plan().await,
            Kind::Cancel => (self.cancel_plan().await).map(|latency| {
                Some(Outcome {
                    kind,
                    latency,
                    result: Ok(false),
                })
            }),
            Kind::Landscape => self.landscape().await,
            Kind::Execute => self.execute().await,
            Kind::Teach => self.teach().await,
            Kind::Record => self.record().await,
            Kind::Reconnect => self.close_and_reconnect().await,
            Kind::Malformed => self.malformed().await,
        };
        match result {
            Ok(Some(outcome)) => outcome,
            Ok(None) => Outcome {
                kind,
                latency: started.elapsed(),
                result: Ok(kind == Kind::Malformed),
            },
            Err(err) => Outcome {
                kind,
                latency: started.elapsed(),
                result: Err(format!("{err:#}")),
            },
        }
    }

    /// Asks and checks that the answer is `want`.
    async fn expect(&mut self, message: Value, want: &[&str]) -> anyhow::Result<Value> {
        ws_client::send(&mut self.socket, &message).await?;
        self.expect_reply(message["id"].as_u64().unwrap_or(0), want).await
    }

    async fn random_scene(&mut self) -> anyhow::Result<Option<Outcome>> {
        let suite = self.suites[self.rng.random_range(0..self.suites.len())].clone();
        let seed: u64 = self.rng.random_range(0..1_000_000);
        let id = self.id();
        let got = self
            .expect(
                json!({ "type": "random_scene", "id": id, "suite": suite, "seed": seed }),
                &["scene"],
            )
            .await?;
        self.scene = got["scene"].clone();
        self.instruction = got["instruction"].as_str().unwrap_or_default().to_string();
        self.has_plan = false;
        self.movable.clear();
        Ok(None)
    }

    /// One object moved up to 3 cm, kept in the workspace and clear of the others (a scene whose
    /// objects overlap is refused by the simulator, rightly, and is not what this tab tests).
    async fn edit(&mut self) -> anyhow::Result<Option<Outcome>> {
        let mut scene = self.scene.clone();
        let n = scene["objects"].as_array().map_or(0, Vec::len);
        if n > 0 {
            let k = self.rng.random_range(0..n);
            let workspace = scene["workspace"].clone();
            let mut moved = [0.0; 2];
            for (axis, range) in [(0, "x"), (1, "y")] {
                let lo = workspace[range][0].as_f64().unwrap_or(0.0) + 0.02;
                let hi = workspace[range][1].as_f64().unwrap_or(0.0) - 0.02;
                let at = scene["objects"][k]["position"][axis]
                    .as_f64()
                    .unwrap_or(0.5 * (lo + hi));
                moved[axis] = (at + self.rng.random_range(-0.03..0.03)).clamp(lo.min(at), hi.max(at));
            }
            if clear_of_others(&scene, k, moved) {
                scene["objects"][k]["position"][0] = json!(moved[0]);
                scene["objects"][k]["position"][1] = json!(moved[1]);
            }
        }
        let id = self.id();
        let got = self
            .expect(json!({ "type": "set_scene", "id": id, "scene": scene }), &["scene"])
            .await?;
        self.scene = got["scene"].clone();
        self.has_plan = false;
        Ok(None)
    }

    /// The instruction as typed so far: any prefix of it.
    async fn parse(&mut self) -> anyhow::Result<Option<Outcome>> {
        let cut = self.rng.random_range(0..=self.instruction.len());
        let cut = (0..=cut)
            .rev()
            .find(|&i| self.instruction.is_char_boundary(i))
            .unwrap_or(0);
        let text = self.instruction[..cut].to_string();
        let id = self.id();
        self.expect(json!({ "type": "parse", "id": id, "text": text }), &["parsed"])
            .await?;
        Ok(None)
    }

    fn settings(&mut self, steps: std::ops::Range<usize>, chains: std::ops::Range<usize>) -> Value {
        json!({
            "steps": self.rng.random_range(steps),
            "chains": self.rng.random_range(chains),
            "noise": 0.01,
            "step_size": 0.03,
            "seed": self.rng.random_range(0..1000u64),
        })
    }

    async fn plan(&mut self) -> anyhow::Result<Option<Outcome>> {
        let id = self.id();
        let settings = if self.rng.random_bool(0.5) {
            Value::Null
        } else {
            self.settings(50..300, 4..17)
        };
        let mut request = json!({ "type": "plan", "id": id, "text": self.instruction });
        if !settings.is_null() {
            request["settings"] = settings;
        }
        let started = self.expect(request, &["plan_started"]).await?;
        self.movable = ids(&started["movable"]);
        self.expect_reply(id, &["plan_done"]).await?;
        self.has_plan = true;
        Ok(None)
    }

    async fn expect_reply(&mut self, id: u64, want: &[&str]) -> anyhow::Result<Value> {
        let mut kinds = want.to_vec();
        kinds.push("error");
        let got = ws_client::reply(&mut self.socket, Some(id), &kinds, ANSWER_WAIT).await?;
        if got["type"] == "error" {
            anyhow::bail!("refused: {}", got["error"]["message"]);
        }
        Ok(got)
    }

    /// A long plan, cancelled a random moment after it started: the cancel's own latency.
    async fn cancel_plan(&mut self) -> anyhow::Result<Duration> {
        let id = self.id();
        let settings = self.settings(1000..2001, 16..33);
        self.expect(
            json!({ "type": "plan", "id": id, "text": self.instruction, "settings": settings }),
            &["plan_started"],
        )
        .await?;
        tokio::time::sleep(Duration::from_millis(self.rng.random_range(0..300))).await;
        let cancelled = Instant::now();
        let cancel = json!({ "type": "cancel", "id": self.id() });
        ws_client::send(&mut self.socket, &cancel).await?;
        self.expect_reply(id, &["cancelled", "plan_done"]).await?;
        self.has_plan = false;
        Ok(cancelled.elapsed())
    }

    async fn landscape(&mut self) -> anyhow::Result<Option<Outcome>> {
        let objects = if self.movable.is_empty() {
            ids_of_objects(&self.scene)
        } else {
            self.movable.clone()
        };
        let Some(object) = objects.get(self.rng.random_range(0..objects.len().max(1))).cloned() else {
            return Ok(None);
        };
        let id = self.id();
        self.expect(
            json!({ "type": "landscape", "id": id, "text": self.instruction, "object": object }),
            &["landscape"],
        )
        .await?;
        Ok(None)
    }

    async fn execute(&mut self) -> anyhow::Result<Option<Outcome>> {
        if !self.has_plan {
            self.plan().await?;
        }
        let id = self.id();
        self.expect(
            json!({ "type": "execute", "id": id, "settings": { "speed": 8.0 } }),
            &["execute_started"],
        )
        .await?;
        if self.rng.random_bool(0.3) {
            tokio::time::sleep(Duration::from_millis(self.rng.random_range(0..1500))).await;
            let cancel = json!({ "type": "cancel", "id": self.id() });
            ws_client::send(&mut self.socket, &cancel).await?;
            self.expect_reply(id, &["executed", "cancelled"]).await?;
        } else {
            self.expect_reply(id, &["executed"]).await?;
        }
        Ok(None)
    }

    /// A relation taught from generated examples under a name of this tab's, then removed.
    async fn teach(&mut self) -> anyhow::Result<Option<Outcome>> {
        self.taught += 1;
        let word = format!("soak{}{}", self.name, letters(self.taught));
        let mut set = srem_eval::novel_example_set(srem_eval::NovelConcept::Near, 5, &mut self.rng)?;
        set.concept = word.clone();
        set.words = vec![word.clone()];
        let examples: Value = serde_json::from_str(&set.to_json())?;
        let id = self.id();
        self.expect(
            json!({ "type": "train", "id": id, "examples": examples, "steps": 30 }),
            &["trained"],
        )
        .await?;
        let id = self.id();
        self.expect(
            json!({ "type": "remove_concept", "id": id, "name": word }),
            &["concepts"],
        )
        .await?;
        Ok(None)
    }

    async fn record(&mut self) -> anyhow::Result<Option<Outcome>> {
        let id = self.id();
        let settings = self.settings(50..150, 4..9);
        let request = json!({ "type": "record_plan", "id": id, "text": self.instruction, "settings": settings });
        if cfg!(feature = "rerun") {
            let got = self.expect(request, &["recording"]).await?;
            anyhow::ensure!(
                got["rrd_base64"].as_str().is_some_and(|s| !s.is_empty()),
                "the recording is empty"
            );
        } else {
            let got = ws_client::ask(&mut self.socket, &request, &["recording", "error"], ANSWER_WAIT).await?;
            anyhow::ensure!(got["type"] == "error", "a build without rerun recorded a plan");
        }
        Ok(None)
    }

    /// Closes the tab (half the time in the middle of a plan) and opens it again.
    async fn close_and_reconnect(&mut self) -> anyhow::Result<Option<Outcome>> {
        if self.rng.random_bool(0.5) {
            let id = self.id();
            let settings = self.settings(500..2001, 8..33);
            self.expect(
                json!({ "type": "plan", "id": id, "text": self.instruction, "settings": settings }),
                &["plan_started"],
            )
            .await?;
        }
        self.reconnect().await?;
        Ok(None)
    }

    /// A new connection that sends the tab's scene back, as the page does.
    async fn reconnect(&mut self) -> anyhow::Result<()> {
        self.socket.close(None).await.ok();
        let (socket, _) = ws_client::connect(self.addr, ANSWER_WAIT).await?;
        self.socket = socket;
        self.has_plan = false;
        self.movable.clear();
        let id = self.id();
        let scene = self.scene.clone();
        self.expect(json!({ "type": "set_scene", "id": id, "scene": scene }), &["scene"])
            .await?;
        Ok(())
    }

    /// A message the server must refuse with an `error` (a parse of garbage gets `parsed` with
    /// its error), keeping the connection.
    async fn malformed(&mut self) -> anyhow::Result<Option<Outcome>> {
        let id = self.id();
        let garbage: String = (0..self.rng.random_range(0..80))
            .map(|_| self.rng.random::<char>())
            .collect();
        let (text, want) = match self.rng.random_range(0..10) {
            0 => ("{\"type\": \"plan\", \"id\": ".to_string(), "error"),
            1 => (garbage.clone(), "error"),
            2 => (json!({ "type": "no_such_request", "id": id }).to_string(), "error"),
            3 => (json!({ "type": "plan", "id": id }).to_string(), "error"),
            4 => (
                json!({ "type": "plan", "id": id, "text": self.instruction, "settings": { "steps": 3000 } })
                    .to_string(),
                "error",
            ),
            5 => (
                json!({ "type": "execute", "id": id, "pose": [0.1, 0.2, 0.3] }).to_string(),
                "error",
            ),
            6 => (
                json!({ "type": "set_scene", "id": id, "scene": { "version": 2 } }).to_string(),
                "error",
            ),
            7 => (format!("{}{}", "[".repeat(5000), "]".repeat(5000)), "error"),
            8 => (
                json!({ "type": "parse", "id": id, "text": garbage }).to_string(),
                "parsed",
            ),
            _ => (
                json!({ "type": "set_scene", "id": id, "scene": "x".repeat(1_100_000) }).to_string(),
                "error",
            ),
        };
        ws_client::send_text(&mut self.socket, text).await?;
        let got = ws_client::reply(&mut self.socket, Some(id), &[want, "error"], ANSWER_WAIT).await?;
        anyhow::ensure!(
            got["type"] == want,
            "a malformed message got {} instead of {want}",
            got["type"]
        );
        if want == "error" {
            let kind = got["error"]["kind"].as_str().unwrap_or_default();
            anyhow::ensure!(!kind.is_empty(), "the refusal has no kind");
        }
        Ok(None)
    }
}

/// Whether object `k` of `scene` centred at `center` keeps clear of every other object, judged
/// by the circles around their footprints (so whatever their turns, clear means clear).
fn clear_of_others(scene: &Value, k: usize, center: [f64; 2]) -> bool {
    let radius = |o: &Value| {
        0.5 * o["size"][0]
            .as_f64()
            .unwrap_or(0.0)
            .hypot(o["size"][1].as_f64().unwrap_or(0.0))
    };
    let objects = scene["objects"].as_array().map_or(&[][..], Vec::as_slice);
    let Some(me) = objects.get(k) else { return false };
    objects.iter().enumerate().filter(|(i, _)| *i != k).all(|(_, other)| {
        let (x, y) = (
            other["position"][0].as_f64().unwrap_or(0.0),
            other["position"][1].as_f64().unwrap_or(0.0),
        );
        (center[0] - x).hypot(center[1] - y) > radius(me) + radius(other) + 0.002
    })
}

/// The ids in a JSON array of strings.
fn ids(value: &Value) -> Vec<String> {
    value
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_string)).collect())
        .unwrap_or_default()
}

fn ids_of_objects(scene: &Value) -> Vec<String> {
    scene["objects"]
        .as_array()
        .map(|a| a.iter().filter_map(|o| o["id"].as_str().map(str::to_string)).collect())
        .unwrap_or_default()
}

/// `n` written in the letters a–z (0 = "a"), for names and words a concept may have.
fn letters(mut n: u64) -> String {
    let mut out = Vec::new();
    loop {
        out.push(b'a' + (n % 26) as u8);
        n /= 26;
        if n == 0 {
            break;
        }
        n -= 1;
    }
    out.reverse();
    String::from_utf8(out).unwrap_or_default()
}
