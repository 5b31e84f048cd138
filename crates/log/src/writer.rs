//! The episode log writer: temporary file, MCAP channels, and one call per frame.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use foxglove::schemas::{
    FrameTransform, FrameTransforms, Pose, PoseInFrame, SceneUpdate, Timestamp, Vector3,
};
use foxglove::Encode;
use phantasis_model::time::micros_to_secs;
use phantasis_model::{Micros, OrientedBox};
use serde::Serialize;

use crate::error::LogError;
use crate::frame::{keys, policy_code, LabeledBox, LogFrame, LogMetadata, PlanLog, Scalars};
use crate::scene::{
    branch_color, existence_color, fill_box, fill_line, reset_scene, timestamp, yaw_quaternion,
    BoxStyle, BODY_HEIGHT_M, EGO_COLOR, EGO_FRAME, MAP_FRAME, OBJECT_COLOR, PHANTOM_COLOR,
    PINNED_COLOR, SHARED_COLOR, TRACK_HEIGHT_M,
};
use crate::schema::{self, PROJECT_SCHEMAS, TOPICS};

/// Target uncompressed size of one MCAP chunk, bytes (fixed, so files are reproducible).
pub const CHUNK_SIZE_BYTES: u64 = 1 << 20;

/// The `library` string of the MCAP header: this crate's (the project's) version only, so a
/// file's bytes depend on the inputs and the pinned dependencies, nothing else.
const LIBRARY: &str = concat!("phantasis-log ", env!("CARGO_PKG_VERSION"));

/// Largest frame time a Foxglove timestamp holds (u32 seconds), µs.
const MAX_TIME_US: Micros = u32::MAX as Micros * 1_000_000;

/// Distinguishes temporary files of logs created by one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes the temporary file when dropped, unless it was renamed to the final name.
struct TempFile {
    path: PathBuf,
    renamed: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.renamed {
            // Best effort: the file may already be gone, and Drop cannot report.
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Writes encoded messages to the MCAP channels, with a reused encoding buffer.
struct Sink {
    mcap: mcap::Writer<BufWriter<File>>,
    channel_ids: [u16; TOPICS.len()],
    sequence: [u32; TOPICS.len()],
    buf: Vec<u8>,
}

impl Sink {
    fn write_buf(&mut self, channel: usize, log_time_ns: u64) -> Result<(), mcap::McapError> {
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_ids[channel],
            sequence: self.sequence[channel],
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.sequence[channel] = self.sequence[channel].wrapping_add(1);
        self.mcap.write_to_known_channel(&header, &self.buf)
    }
}

/// An MCAP log of one episode being written.
///
/// Created under a temporary name in the target directory and renamed to its final name by
/// [`finish`](Self::finish) only. Dropping it unfinished (an error, a panic) removes the
/// temporary file; a killed process leaves at most a hidden `*.tmp` file, never a file under
/// the final name.
pub struct EpisodeLog {
    // Field order matters: the MCAP writer (which owns the open file) drops before the
    // temporary file guard removes the file.
    sink: Sink,
    temp: TempFile,
    final_path: PathBuf,
    last_time_us: Option<Micros>,
    scene: SceneUpdate,
    transforms: FrameTransforms,
    pose: PoseInFrame,
    t_s: Vec<f64>,
}

/// `/metrics` message (field names are the plot paths; see the crate docs).
#[derive(Serialize)]
struct MetricsJson {
    time_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_mps: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    accel_mps2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    jerk_mps3: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    existence: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    w_a: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    w_b: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    solve_time_us: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    policy: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    policy_code: Option<u8>,
}

/// One branch in a `/plan/profile` message.
#[derive(Serialize)]
struct BranchJson<'a> {
    weight: f64,
    s_m: &'a [f64],
}

/// `/plan/profile` message.
#[derive(Serialize)]
struct ProfileJson<'a> {
    time_s: f64,
    policy: &'static str,
    policy_code: u8,
    #[serde(skip_serializing_if = "Option::is_none")]
    fallback: Option<&'a str>,
    pin: usize,
    t_s: &'a [f64],
    #[serde(rename = "A", skip_serializing_if = "Option::is_none")]
    a: Option<BranchJson<'a>>,
    #[serde(rename = "B", skip_serializing_if = "Option::is_none")]
    b: Option<BranchJson<'a>>,
    #[serde(rename = "Z", skip_serializing_if = "Option::is_none")]
    z: Option<BranchJson<'a>>,
}

/// The branch names that have a topic, with their channel index.
const BRANCH_TOPICS: [(&str, usize); 3] = [
    ("A", schema::PLAN_A),
    ("B", schema::PLAN_B),
    ("Z", schema::PLAN_Z),
];

impl EpisodeLog {
    /// Starts a log that will be named `path` once [`finish`](Self::finish)ed, and writes
    /// the metadata record (`meta` plus the project's version under [`keys::VERSION`]).
    ///
    /// The data goes to `.{file name}.{pid}.{n}.tmp` in the same directory until then. An
    /// existing file at `path` is replaced only by a successful `finish`.
    pub fn create(path: &Path, meta: &LogMetadata) -> Result<EpisodeLog, LogError> {
        let file_name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| LogError::BadPath(path.to_path_buf()))?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp_path = dir.join(format!(".{file_name}.{}.{n}.tmp", std::process::id()));
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp_path)
            .map_err(|source| LogError::Io {
                action: "creating",
                path: temp_path.clone(),
                source,
            })?;
        // From here on the guard removes the temporary file on every early return.
        let temp = TempFile {
            path: temp_path,
            renamed: false,
        };
        let mcap_err = |source| LogError::Mcap {
            path: temp.path.clone(),
            source,
        };

        let mut mcap = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE_BYTES))
            // Single-threaded zstd: the output then does not depend on the machine's cores.
            .compression_threads(0)
            .profile("")
            .library(LIBRARY)
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;

        let mut entries = meta.entries.clone();
        entries.insert(
            keys::VERSION.to_owned(),
            env!("CARGO_PKG_VERSION").to_owned(),
        );
        mcap.write_metadata(&mcap::records::Metadata {
            name: keys::RECORD_NAME.to_owned(),
            metadata: entries,
        })
        .map_err(mcap_err)?;

        let channel_ids = register_channels(&mut mcap).map_err(mcap_err)?;
        let transforms = FrameTransforms {
            transforms: vec![FrameTransform {
                parent_frame_id: MAP_FRAME.to_owned(),
                child_frame_id: EGO_FRAME.to_owned(),
                ..FrameTransform::default()
            }],
        };
        let pose = PoseInFrame {
            frame_id: MAP_FRAME.to_owned(),
            ..PoseInFrame::default()
        };
        Ok(EpisodeLog {
            sink: Sink {
                mcap,
                channel_ids,
                sequence: [0; TOPICS.len()],
                buf: Vec::new(),
            },
            temp,
            final_path: path.to_path_buf(),
            last_time_us: None,
            scene: SceneUpdate::default(),
            transforms,
            pose,
            t_s: Vec::new(),
        })
    }

    /// Writes one frame: transform, ego pose, scene boxes, scalars and, when the frame
    /// carries a new plan, the plan's lines and profile. All at log time = publish time =
    /// `frame.time_us`.
    ///
    /// Rejects (and writes nothing of) a frame with a non-finite number, a probability
    /// outside [0, 1], a time before the previous frame's, or a malformed plan.
    pub fn write_frame(&mut self, frame: &LogFrame) -> Result<(), LogError> {
        validate(frame, self.last_time_us)?;
        self.last_time_us = Some(frame.time_us);
        let t_ns = frame.time_us as u64 * 1000;
        let stamp = timestamp(frame.time_us);
        let ego = &frame.ego;

        let tf = &mut self.transforms.transforms[0];
        tf.timestamp = Some(stamp);
        tf.translation = Some(Vector3 {
            x: ego.x,
            y: ego.y,
            z: 0.0,
        });
        tf.rotation = Some(yaw_quaternion(ego.yaw));
        self.encode(schema::TF, t_ns, Which::Transforms)?;

        self.pose.timestamp = Some(stamp);
        self.pose.pose = Some(Pose {
            position: Some(Vector3 {
                x: ego.x,
                y: ego.y,
                z: 0.0,
            }),
            orientation: Some(yaw_quaternion(ego.yaw)),
        });
        self.encode(schema::EGO_POSE, t_ns, Which::Pose)?;

        reset_scene(&mut self.scene, stamp, 1);
        let style = BoxStyle {
            prefix: "ego",
            height_m: BODY_HEIGHT_M,
            color: EGO_COLOR,
        };
        fill_box(
            &mut self.scene.entities[0],
            stamp,
            &style,
            None,
            &frame.ego_box,
            None,
        );
        self.encode(schema::SCENE_EGO, t_ns, Which::Scene)?;

        let style = BoxStyle {
            prefix: "object/",
            height_m: BODY_HEIGHT_M,
            color: OBJECT_COLOR,
        };
        self.write_truth(
            schema::SCENE_OBJECTS,
            t_ns,
            stamp,
            &style,
            "obj",
            &frame.objects,
        )?;
        let style = BoxStyle {
            prefix: "phantom/",
            height_m: BODY_HEIGHT_M,
            color: PHANTOM_COLOR,
        };
        self.write_truth(
            schema::TRUTH_PHANTOMS,
            t_ns,
            stamp,
            &style,
            "phantom",
            &frame.phantoms,
        )?;

        reset_scene(&mut self.scene, stamp, frame.tracks.len());
        for (entity, track) in self.scene.entities.iter_mut().zip(&frame.tracks) {
            let style = BoxStyle {
                prefix: "track/",
                height_m: TRACK_HEIGHT_M,
                color: existence_color(track.existence),
            };
            let label = format_args!("#{} p={:.2}", track.id, track.existence);
            fill_box(
                entity,
                stamp,
                &style,
                Some(track.id),
                &track.bbox,
                Some(label),
            );
        }
        self.encode(schema::SCENE_TRACKS, t_ns, Which::Scene)?;

        self.write_metrics(t_ns, frame.time_us, &frame.scalars)?;
        if let Some(plan) = &frame.plan {
            self.write_plan(t_ns, stamp, frame.time_us, plan)?;
        }
        Ok(())
    }

    /// Completes the file (summary, indexes, footer), syncs it to disk and renames it to its
    /// final name, which it returns. On error the temporary file is removed and no file
    /// appears under the final name.
    pub fn finish(self) -> Result<PathBuf, LogError> {
        let EpisodeLog {
            sink,
            mut temp,
            final_path,
            ..
        } = self;
        let mut mcap = sink.mcap;
        mcap.finish().map_err(|source| LogError::Mcap {
            path: temp.path.clone(),
            source,
        })?;
        let file = mcap.into_inner().into_inner().map_err(|e| LogError::Io {
            action: "flushing",
            path: temp.path.clone(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(|source| LogError::Io {
            action: "syncing",
            path: temp.path.clone(),
            source,
        })?;
        drop(file);
        fs::rename(&temp.path, &final_path).map_err(|source| LogError::Io {
            action: "renaming to",
            path: final_path.clone(),
            source,
        })?;
        temp.renamed = true;
        Ok(final_path)
    }

    /// The name the log gets once finished.
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// The temporary file the log is written to until it is finished.
    pub fn temp_path(&self) -> &Path {
        &self.temp.path
    }

    fn write_truth(
        &mut self,
        channel: usize,
        t_ns: u64,
        stamp: Timestamp,
        style: &BoxStyle<'_>,
        word: &str,
        boxes: &[LabeledBox],
    ) -> Result<(), LogError> {
        reset_scene(&mut self.scene, stamp, boxes.len());
        for (entity, b) in self.scene.entities.iter_mut().zip(boxes) {
            let label = format_args!("{word} {}", b.id);
            fill_box(entity, stamp, style, Some(b.id), &b.bbox, Some(label));
        }
        self.encode(channel, t_ns, Which::Scene)
    }

    fn write_metrics(&mut self, t_ns: u64, time_us: Micros, s: &Scalars) -> Result<(), LogError> {
        let msg = MetricsJson {
            time_s: micros_to_secs(time_us),
            speed_mps: s.speed_mps,
            accel_mps2: s.accel_mps2,
            jerk_mps3: s.jerk_mps3,
            existence: s.existence,
            w_a: s.w_a,
            w_b: s.w_b,
            solve_time_us: s.solve_time_us,
            policy: s.policy.map(|p| p.as_str()),
            policy_code: s.policy.map(policy_code),
        };
        self.write_json(schema::METRICS, t_ns, &msg)
    }

    fn write_plan(
        &mut self,
        t_ns: u64,
        stamp: Timestamp,
        time_us: Micros,
        plan: &PlanLog,
    ) -> Result<(), LogError> {
        let p = plan.pin;
        // Validated: at least one branch, all of length n >= 2P + 2.
        let first = &plan.branches[0];
        reset_scene(&mut self.scene, stamp, 2);
        fill_line(
            &mut self.scene.entities[0],
            stamp,
            "pinned",
            &first.points[..=p],
            PINNED_COLOR,
        );
        fill_line(
            &mut self.scene.entities[1],
            stamp,
            "shared",
            &first.points[p..=2 * p],
            SHARED_COLOR,
        );
        self.encode(schema::PLAN_SHARED, t_ns, Which::Scene)?;

        for (name, channel) in BRANCH_TOPICS {
            match plan.branches.iter().find(|b| b.name == name) {
                Some(b) => {
                    reset_scene(&mut self.scene, stamp, 1);
                    let color = branch_color(name, b.weight);
                    // The tail is drawn from the shared segment's end so the lines join.
                    fill_line(
                        &mut self.scene.entities[0],
                        stamp,
                        "tail",
                        &b.points[2 * p..],
                        color,
                    );
                }
                None => reset_scene(&mut self.scene, stamp, 0),
            }
            self.encode(channel, t_ns, Which::Scene)?;
        }

        let n = first.s_m.len();
        self.t_s.clear();
        self.t_s
            .extend((0..n).map(|i| micros_to_secs(plan.t0_us + i as Micros * plan.ts_us)));
        let branch = |name: &str| {
            plan.branches
                .iter()
                .find(|b| b.name == name)
                .map(|b| BranchJson {
                    weight: b.weight,
                    s_m: &b.s_m,
                })
        };
        let msg = ProfileJson {
            time_s: micros_to_secs(time_us),
            policy: plan.policy.as_str(),
            policy_code: policy_code(plan.policy),
            fallback: plan.fallback.as_deref(),
            pin: p,
            t_s: &self.t_s,
            a: branch("A"),
            b: branch("B"),
            z: branch("Z"),
        };
        let sink = &mut self.sink;
        sink.buf.clear();
        serde_json::to_writer(&mut sink.buf, &msg).map_err(|e| LogError::Encode {
            topic: TOPICS[schema::PLAN_PROFILE].topic,
            message: e.to_string(),
        })?;
        sink.write_buf(schema::PLAN_PROFILE, t_ns)
            .map_err(|source| LogError::Mcap {
                path: self.temp.path.clone(),
                source,
            })
    }

    fn write_json(
        &mut self,
        channel: usize,
        t_ns: u64,
        msg: &impl Serialize,
    ) -> Result<(), LogError> {
        self.sink.buf.clear();
        serde_json::to_writer(&mut self.sink.buf, msg).map_err(|e| LogError::Encode {
            topic: TOPICS[channel].topic,
            message: e.to_string(),
        })?;
        self.sink
            .write_buf(channel, t_ns)
            .map_err(|source| LogError::Mcap {
                path: self.temp.path.clone(),
                source,
            })
    }

    /// Encodes one of the reused protobuf messages and writes it to `channel`.
    fn encode(&mut self, channel: usize, t_ns: u64, which: Which) -> Result<(), LogError> {
        self.sink.buf.clear();
        let encoded = match which {
            Which::Transforms => self.transforms.encode(&mut self.sink.buf),
            Which::Pose => self.pose.encode(&mut self.sink.buf),
            Which::Scene => self.scene.encode(&mut self.sink.buf),
        };
        encoded.map_err(|e| LogError::Encode {
            topic: TOPICS[channel].topic,
            message: e.to_string(),
        })?;
        self.sink
            .write_buf(channel, t_ns)
            .map_err(|source| LogError::Mcap {
                path: self.temp.path.clone(),
                source,
            })
    }
}

/// Which reused protobuf message to encode.
#[derive(Clone, Copy)]
enum Which {
    Transforms,
    Pose,
    Scene,
}

/// Adds the schemas and the channels of [`TOPICS`], in that order; returns the channel ids.
fn register_channels(
    mcap: &mut mcap::Writer<BufWriter<File>>,
) -> Result<[u16; TOPICS.len()], mcap::McapError> {
    let mut schema_ids: BTreeMap<&str, (u16, &str)> = BTreeMap::new();
    let foxglove_schemas = [
        FrameTransforms::get_schema(),
        PoseInFrame::get_schema(),
        SceneUpdate::get_schema(),
    ];
    for s in foxglove_schemas.iter().flatten() {
        let id = mcap.add_schema(&s.name, &s.encoding, &s.data)?;
        schema_ids.insert(s.name.as_str(), (id, "protobuf"));
    }
    for (name, text) in PROJECT_SCHEMAS {
        let id = mcap.add_schema(name, "jsonschema", text.as_bytes())?;
        schema_ids.insert(name, (id, "json"));
    }
    let mut ids = [0u16; TOPICS.len()];
    let no_metadata = BTreeMap::new();
    for (slot, info) in ids.iter_mut().zip(TOPICS.iter()) {
        // Every topic's schema is one of those just added (checked by the tests).
        let (schema_id, encoding) = schema_ids.get(info.schema).copied().unwrap_or((0, "json"));
        *slot = mcap.add_channel(schema_id, info.topic, encoding, &no_metadata)?;
    }
    Ok(ids)
}

fn finite(value: f64, field: impl FnOnce() -> String) -> Result<(), LogError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LogError::NonFinite {
            field: field(),
            value,
        })
    }
}

fn unit(value: f64, field: impl Fn() -> String) -> Result<(), LogError> {
    finite(value, &field)?;
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(LogError::OutOfUnitRange {
            field: field(),
            value,
        })
    }
}

fn check_box(b: &OrientedBox, name: impl Fn() -> String) -> Result<(), LogError> {
    for (v, f) in [
        (b.x, "x"),
        (b.y, "y"),
        (b.yaw, "yaw"),
        (b.length, "length"),
        (b.width, "width"),
    ] {
        finite(v, || format!("{}.{f}", name()))?;
    }
    Ok(())
}

/// Checks a frame before anything of it is written.
fn validate(frame: &LogFrame, last_time_us: Option<Micros>) -> Result<(), LogError> {
    let t = frame.time_us;
    let bad_time = |reason| Err(LogError::BadTime { time_us: t, reason });
    if t < 0 {
        return bad_time("negative");
    }
    if t > MAX_TIME_US {
        return bad_time("beyond the range of a Foxglove timestamp");
    }
    if last_time_us.is_some_and(|last| t < last) {
        return bad_time("earlier than the previous frame");
    }
    let e = &frame.ego;
    for (v, f) in [
        (e.x, "x"),
        (e.y, "y"),
        (e.yaw, "yaw"),
        (e.v, "v"),
        (e.a, "a"),
        (e.steer, "steer"),
    ] {
        finite(v, || format!("ego.{f}"))?;
    }
    check_box(&frame.ego_box, || "ego_box".to_owned())?;
    for (i, o) in frame.objects.iter().enumerate() {
        check_box(&o.bbox, || format!("objects[{i}]"))?;
    }
    for (i, o) in frame.phantoms.iter().enumerate() {
        check_box(&o.bbox, || format!("phantoms[{i}]"))?;
    }
    for (i, tr) in frame.tracks.iter().enumerate() {
        check_box(&tr.bbox, || format!("tracks[{i}]"))?;
        unit(tr.existence, || format!("tracks[{i}].existence"))?;
    }
    let s = &frame.scalars;
    for (v, f) in [
        (s.speed_mps, "speed_mps"),
        (s.accel_mps2, "accel_mps2"),
        (s.jerk_mps3, "jerk_mps3"),
        (s.solve_time_us, "solve_time_us"),
    ] {
        if let Some(v) = v {
            finite(v, || format!("scalars.{f}"))?;
        }
    }
    for (v, f) in [(s.existence, "existence"), (s.w_a, "w_a"), (s.w_b, "w_b")] {
        if let Some(v) = v {
            unit(v, || format!("scalars.{f}"))?;
        }
    }
    if let Some(plan) = &frame.plan {
        validate_plan(plan, t)?;
    }
    Ok(())
}

fn validate_plan(plan: &PlanLog, time_us: Micros) -> Result<(), LogError> {
    let bad = |reason: String| Err(LogError::BadPlan { time_us, reason });
    let p = plan.pin;
    if p < 1 {
        return bad("pin must be at least 1".to_owned());
    }
    if plan.ts_us <= 0 {
        return bad(format!("ts_us = {} must be positive", plan.ts_us));
    }
    if plan.t0_us < 0 {
        return bad(format!("t0_us = {} is negative", plan.t0_us));
    }
    let Some(first) = plan.branches.first() else {
        return bad("no branches".to_owned());
    };
    let n = first.s_m.len();
    if n < 2 * p + 2 {
        return bad(format!(
            "{n} support points, need at least 2·pin + 2 = {}",
            2 * p + 2
        ));
    }
    let last_t = (n as i128 - 1) * plan.ts_us as i128 + plan.t0_us as i128;
    if last_t > MAX_TIME_US as i128 {
        return bad("the time grid exceeds the range of a timestamp".to_owned());
    }
    for (k, b) in plan.branches.iter().enumerate() {
        if !BRANCH_TOPICS.iter().any(|(name, _)| *name == b.name) {
            return bad(format!("branch {k} is named {:?}, not A, B or Z", b.name));
        }
        if plan.branches[..k].iter().any(|o| o.name == b.name) {
            return bad(format!("two branches are named {:?}", b.name));
        }
        if b.s_m.len() != n || b.points.len() != n {
            return bad(format!(
                "branch {} has {} positions and {} points, expected {n} of each",
                b.name,
                b.s_m.len(),
                b.points.len()
            ));
        }
        unit(b.weight, || format!("plan.branches[{k}].weight"))?;
        for (i, (&s, &(x, y))) in b.s_m.iter().zip(&b.points).enumerate() {
            finite(s, || format!("plan.branches[{k}].s_m[{i}]"))?;
            finite(x, || format!("plan.branches[{k}].points[{i}].x"))?;
            finite(y, || format!("plan.branches[{k}].points[{i}].y"))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{BranchLine, Scalars, TrackBox};
    use phantasis_model::{EgoState, Policy};

    fn bbox() -> OrientedBox {
        OrientedBox {
            x: 1.0,
            y: 2.0,
            yaw: 0.1,
            length: 4.5,
            width: 1.8,
        }
    }

    fn plan(n: usize, names: &[&str]) -> PlanLog {
        PlanLog {
            policy: Policy::C,
            fallback: None,
            t0_us: 0,
            ts_us: 100_000,
            pin: 2,
            branches: names
                .iter()
                .map(|name| BranchLine {
                    name: (*name).to_owned(),
                    weight: 0.5,
                    s_m: (0..n).map(|i| i as f64).collect(),
                    points: (0..n).map(|i| (i as f64, 0.0)).collect(),
                })
                .collect(),
        }
    }

    fn frame(time_us: Micros) -> LogFrame {
        LogFrame {
            time_us,
            ego: EgoState::default(),
            ego_box: bbox(),
            objects: vec![],
            phantoms: vec![],
            tracks: vec![TrackBox {
                id: 1,
                bbox: bbox(),
                existence: 0.4,
            }],
            plan: Some(plan(6, &["A", "B"])),
            scalars: Scalars {
                w_a: Some(0.6),
                ..Scalars::default()
            },
        }
    }

    fn plan_error(p: PlanLog) -> String {
        let mut f = frame(0);
        f.plan = Some(p);
        match validate(&f, None) {
            Err(LogError::BadPlan { reason, .. }) => reason,
            other => panic!("expected BadPlan, got {other:?}"),
        }
    }

    #[test]
    fn accepts_a_well_formed_frame_and_equal_times() {
        assert!(validate(&frame(200), None).is_ok());
        assert!(validate(&frame(200), Some(200)).is_ok());
    }

    #[test]
    fn rejects_bad_times() {
        for (t, last) in [(-1, None), (100, Some(200)), (MAX_TIME_US + 1, None)] {
            assert!(
                matches!(validate(&frame(t), last), Err(LogError::BadTime { .. })),
                "{t}"
            );
        }
    }

    #[test]
    fn rejects_probabilities_outside_the_unit_interval() {
        let mut f = frame(0);
        f.tracks[0].existence = 1.5;
        match validate(&f, None) {
            Err(LogError::OutOfUnitRange { field, value }) => {
                assert_eq!((field.as_str(), value), ("tracks[0].existence", 1.5));
            }
            other => panic!("{other:?}"),
        }
        let mut f = frame(0);
        f.scalars.w_b = Some(-0.1);
        assert!(matches!(
            validate(&f, None),
            Err(LogError::OutOfUnitRange { .. })
        ));
        let mut f = frame(0);
        f.scalars.speed_mps = Some(f64::INFINITY);
        assert!(matches!(
            validate(&f, None),
            Err(LogError::NonFinite { .. })
        ));
    }

    #[test]
    fn rejects_malformed_plans() {
        // n = 5 < 2·2 + 2: no tail point beyond the shared segment.
        assert!(plan_error(plan(5, &["A"])).contains("at least"));
        assert!(plan_error(plan(6, &["C"])).contains("not A, B or Z"));
        assert!(plan_error(plan(6, &["A", "A"])).contains("two branches"));
        assert!(plan_error(plan(6, &[])).contains("no branches"));
        let mut p = plan(6, &["A", "B"]);
        p.branches[1].points.pop();
        assert!(plan_error(p).contains("expected 6"));
        let mut p = plan(6, &["A"]);
        p.pin = 0;
        assert!(plan_error(p).contains("pin"));
        let mut p = plan(6, &["A"]);
        p.ts_us = 0;
        assert!(plan_error(p).contains("positive"));
    }
}
