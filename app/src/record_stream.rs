//! An in-memory Rerun recording written with Rerun's own chunk and `.rrd` encoding crates, in
//! place of the `rerun` SDK's `RecordingStream` (whose gRPC client, batcher threads and importers
//! a file writer never uses; they were most of a clean build).
//!
//! It holds a current time per timeline (the SDK's `set_time_*`), gathers the rows logged under
//! one entity path with one set of timelines into chunks, and encodes them after the store info
//! and the recording's properties, as `RecordingStream` with a memory sink does. Unlike the SDK it
//! adds no `log_time` / `log_tick` timelines: a plan's recording is on `langevin_step` and
//! `sim_time` only.

use std::collections::BTreeMap;

use anyhow::Context as _;
use re_chunk::{Chunk, ChunkBuilder, EntityPath, RowId, TimePoint, TimelineName};
use re_log_types::{LogMsg, SetStoreInfo, StoreId, StoreInfo, StoreKind, StoreSource, TimeCell};
use re_sdk_types::AsComponents;
use re_sdk_types::archetypes::RecordingInfo;

/// Rows per chunk at most (the SDK's batcher cuts chunks of a few thousand rows too).
const MAX_ROWS_PER_CHUNK: usize = 1024;

/// The rows of one entity path on one set of timelines (none: static), not yet encoded.
struct OpenChunk {
    builder: ChunkBuilder,
    rows: usize,
}

/// A recording being written: its store, the current time and the chunks gathered so far.
pub(crate) struct Recording {
    store_info: StoreInfo,
    /// The time every later `log` is stamped with, one cell per timeline set so far.
    now: TimePoint,
    /// Chunks still taking rows, by entity path and timeline names.
    open: BTreeMap<(EntityPath, Vec<TimelineName>), OpenChunk>,
    /// Chunks full or closed, in the order they were closed.
    done: Vec<Chunk>,
}

impl Recording {
    /// A new recording of application `application_id`, with a fresh recording id and its start
    /// time as a property (what the viewer lists it by).
    pub(crate) fn new(application_id: &'static str) -> anyhow::Result<Self> {
        let store_id = StoreId::random(StoreKind::Recording, application_id);
        let mut recording = Self {
            store_info: StoreInfo::new(store_id, StoreSource::Other("srem".to_string())),
            now: TimePoint::default(),
            open: BTreeMap::new(),
            done: Vec::new(),
        };
        let properties = RecordingInfo::new().with_start_time(re_sdk_types::components::Timestamp::now());
        recording.log_at(EntityPath::properties(), TimePoint::default(), &properties)?;
        Ok(recording)
    }

    /// Sets `timeline` to sequence number `step` for everything logged after.
    pub(crate) fn set_time_sequence(&mut self, timeline: &'static str, step: i64) {
        self.now.insert_cell(timeline, TimeCell::from_sequence(step));
    }

    /// Sets `timeline` to `secs` seconds (a duration) for everything logged after.
    pub(crate) fn set_duration_secs(&mut self, timeline: &'static str, secs: f64) -> anyhow::Result<()> {
        let duration = std::time::Duration::try_from_secs_f64(secs)
            .with_context(|| format!("{timeline} = {secs} s is not a duration"))?;
        self.now.insert_cell(timeline, TimeCell::from(duration));
        Ok(())
    }

    /// Logs `archetype` under `path` at the current time.
    pub(crate) fn log(&mut self, path: impl Into<EntityPath>, archetype: &dyn AsComponents) -> anyhow::Result<()> {
        let now = self.now.clone();
        self.log_at(path.into(), now, archetype)
    }

    /// Logs `archetype` under `path` for all times.
    pub(crate) fn log_static(
        &mut self,
        path: impl Into<EntityPath>,
        archetype: &dyn AsComponents,
    ) -> anyhow::Result<()> {
        self.log_at(path.into(), TimePoint::default(), archetype)
    }

    fn log_at(&mut self, path: EntityPath, time: TimePoint, archetype: &dyn AsComponents) -> anyhow::Result<()> {
        let timelines: Vec<TimelineName> = time.timeline_names().copied().collect();
        let key = (path.clone(), timelines);
        let open = self.open.remove(&key).unwrap_or_else(|| OpenChunk {
            builder: Chunk::builder(path.clone()),
            rows: 0,
        });
        let open = OpenChunk {
            builder: open.builder.with_archetype(RowId::new(), time, archetype),
            rows: open.rows + 1,
        };
        if open.rows >= MAX_ROWS_PER_CHUNK {
            self.done
                .push(open.builder.build().with_context(|| format!("a chunk of {path}"))?);
        } else {
            self.open.insert(key, open);
        }
        Ok(())
    }

    /// The recording as the bytes of an `.rrd` file.
    pub(crate) fn into_rrd_bytes(self) -> anyhow::Result<Vec<u8>> {
        let Self {
            store_info,
            open,
            mut done,
            ..
        } = self;
        for ((path, _), chunk) in open {
            done.push(chunk.builder.build().with_context(|| format!("a chunk of {path}"))?);
        }
        let store_id = store_info.store_id.clone();
        let mut messages = vec![LogMsg::SetStoreInfo(SetStoreInfo {
            row_id: *RowId::new(),
            info: store_info,
        })];
        for chunk in done {
            let arrow = chunk.to_arrow_msg().context("cannot serialise a chunk")?;
            messages.push(LogMsg::ArrowMsg(store_id.clone(), arrow));
        }
        re_log_encoding::Encoder::encode(messages.into_iter().map(Ok)).context("cannot encode the recording")
    }
}
