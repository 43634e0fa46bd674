//! Reading a recording back: `bridge replay` rebuilds the run's files from it, `bridge
//! compare` reads the fluid fields of it. The one place a run.mcap is parsed.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use super::messages::*;
use super::CHANNELS;

/// What can go wrong reading a recording.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a readable MCAP recording: {why}")]
    Mcap { path: PathBuf, why: String },
    #[error("{path}: no /run/info message: not a bridge recording")]
    NotBridge { path: PathBuf },
    #[error("{path}: missing: the recording goes on to {last} (a resumed run writes run.1.mcap, run.2.mcap, ... and every one is needed)")]
    MissingSegment { path: PathBuf, last: PathBuf },
    #[error("{path}: not segment {k} of a resumed run's recording (no matching `resumed` in its /run/info): a file left by another run?")]
    NotASegment { path: PathBuf, k: usize },
    #[error("{path}: cut short: {read} of the {want} messages written up to the checkpoint of step {step} ({why})")]
    CutShort {
        path: PathBuf,
        read: u64,
        want: u64,
        step: u64,
        why: String,
    },
    #[error("{path}: {topic}: {source}")]
    Message {
        path: PathBuf,
        topic: String,
        source: serde_json::Error,
    },
}

/// One decoded message.
#[derive(Clone, Debug)]
pub enum Message {
    Info(RunInfo),
    OutputParticles(ParticlesMsg),
    Energy(EnergyMsg),
    FluidTotals(FluidTotalsMsg),
    FluidFields(FluidFieldsMsg),
    ExchangeParticles(ParticlesMsg),
    Forces(ForcesMsg),
    VoidFraction(VoidFractionMsg),
    Scalars(ExchangeScalarsMsg),
    /// A channel read as-is (the Foxglove scene) or unknown to this version.
    Other(String),
}

/// One file of a recording.
struct Segment {
    path: PathBuf,
    buf: Vec<u8>,
    /// Where the next segment takes over (None for the last one).
    cut: Option<ResumedInfo>,
}

/// A recording held in memory: run.mcap and, for a resumed run, the segments run.1.mcap,
/// run.2.mcap, ... that continue it, read in order as one recording.
pub struct Recording {
    path: PathBuf,
    segments: Vec<Segment>,
}

/// The numbers k of the files run.k.mcap (k >= 1) in `dir`, in order.
pub fn segments_in(dir: &Path) -> std::io::Result<Vec<u32>> {
    let mut ks = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(d) => d,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(ks),
        Err(e) => return Err(e),
    };
    for e in entries {
        let name = e?.file_name();
        let name = name.to_string_lossy();
        let k = name
            .strip_prefix("run.")
            .and_then(|n| n.strip_suffix(".mcap"))
            .and_then(|n| n.parse::<u32>().ok());
        if let Some(k) = k.filter(|&k| k > 0) {
            ks.push(k);
        }
    }
    ks.sort_unstable();
    Ok(ks)
}

fn read(path: &Path) -> Result<Segment, ReadError> {
    let buf = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(Segment {
        path: path.to_path_buf(),
        buf,
        cut: None,
    })
}

impl Segment {
    fn bad(&self, why: impl std::fmt::Display) -> ReadError {
        ReadError::Mcap {
            path: self.path.clone(),
            why: why.to_string(),
        }
    }

    fn cut_short(&self, c: &ResumedInfo, n: u64, why: impl std::fmt::Display) -> ReadError {
        ReadError::CutShort {
            path: self.path.clone(),
            read: n,
            want: c.previous_messages.unwrap_or(0),
            step: c.step,
            why: why.to_string(),
        }
    }

    fn decode(&self, topic: &str, data: &[u8]) -> Result<Message, ReadError> {
        fn de<T: DeserializeOwned>(s: &Segment, topic: &str, d: &[u8]) -> Result<T, ReadError> {
            serde_json::from_slice(d).map_err(|source| ReadError::Message {
                path: s.path.clone(),
                topic: topic.into(),
                source,
            })
        }
        Ok(match topic {
            "/run/info" => Message::Info(de(self, topic, data)?),
            "/output/particles" => Message::OutputParticles(de(self, topic, data)?),
            "/output/energy" => Message::Energy(de(self, topic, data)?),
            "/output/fluid" => Message::FluidTotals(de(self, topic, data)?),
            "/fluid/fields" => Message::FluidFields(de(self, topic, data)?),
            "/exchange/particles" => Message::ExchangeParticles(de(self, topic, data)?),
            "/exchange/forces" => Message::Forces(de(self, topic, data)?),
            "/exchange/void_fraction" => Message::VoidFraction(de(self, topic, data)?),
            "/exchange/scalars" => Message::Scalars(de(self, topic, data)?),
            other => Message::Other(other.to_string()),
        })
    }

    fn info(&self) -> Result<RunInfo, ReadError> {
        for m in mcap::MessageStream::new(&self.buf).map_err(|e| self.bad(e))? {
            let m = m.map_err(|e| self.bad(e))?;
            if m.channel.topic == "/run/info" {
                if let Message::Info(i) = self.decode("/run/info", &m.data)? {
                    return Ok(i);
                }
            }
        }
        Err(ReadError::NotBridge {
            path: self.path.clone(),
        })
    }
}

impl Recording {
    /// Reads `path`: a run folder or its run.mcap is read with the segments a resume wrote
    /// after it (every one from run.1.mcap to the highest, or an error naming the one
    /// missing); any other file is read alone.
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        let path = if path.is_dir() {
            path.join("run.mcap")
        } else {
            path.to_path_buf()
        };
        let mut segments = vec![read(&path)?];
        if path.file_name().is_some_and(|n| n == "run.mcap") {
            let dir = path.parent().unwrap_or(Path::new("."));
            let io = |source| ReadError::Io {
                path: dir.to_path_buf(),
                source,
            };
            let ks = segments_in(dir).map_err(io)?;
            let last = ks.last().copied().unwrap_or(0);
            for k in 1..=last {
                let p = dir.join(super::segment_name(k));
                if !ks.contains(&k) {
                    return Err(ReadError::MissingSegment {
                        path: p,
                        last: dir.join(super::segment_name(last)),
                    });
                }
                segments.push(read(&p)?);
            }
        }
        let mut rec = Self { path, segments };
        for k in 1..rec.segments.len() {
            let s = &rec.segments[k];
            let info = s.info()?;
            let resumed = info.resumed.filter(|r| r.segment as usize == k);
            let Some(resumed) = resumed else {
                return Err(ReadError::NotASegment {
                    path: s.path.clone(),
                    k,
                });
            };
            rec.segments[k - 1].cut = Some(resumed);
        }
        Ok(rec)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Calls `f` with every message in the order they were written, decoded one at a time
    /// (a recording with the fields of every exchange does not fit in memory decoded).
    /// Of a segment a resume took over from, only the messages up to its checkpoint are
    /// read; of the later segments, their `/run/info` is not (the first one's stands).
    pub fn each<E: From<ReadError>>(
        &self,
        mut f: impl FnMut(Message) -> Result<(), E>,
    ) -> Result<(), E> {
        for (k, s) in self.segments.iter().enumerate() {
            let cut = s.cut.as_ref();
            let mut n = 0u64;
            for m in mcap::MessageStream::new(&s.buf).map_err(|e| s.bad(e))? {
                if cut.is_some_and(|c| c.previous_messages.is_some_and(|want| n >= want)) {
                    break;
                }
                let m = match (m, cut) {
                    (Ok(m), _) => m,
                    (Err(e), Some(c)) => return Err(s.cut_short(c, n, e).into()),
                    (Err(e), None) => return Err(s.bad(e).into()),
                };
                let past = cut.is_some_and(|c| {
                    c.previous_messages.is_none() && m.log_time > super::log_time(c.time)
                });
                if past {
                    break;
                }
                n += 1;
                if k > 0 && m.channel.topic == "/run/info" {
                    continue;
                }
                f(s.decode(&m.channel.topic, &m.data)?)?;
            }
            if let Some(c) = cut.filter(|c| c.previous_messages.is_some_and(|want| n < want)) {
                return Err(s.cut_short(c, n, "the file ends").into());
            }
        }
        Ok(())
    }

    /// The first message on `/run/info` (of run.mcap).
    pub fn info(&self) -> Result<RunInfo, ReadError> {
        self.segments[0].info()
    }

    /// The `scene.json` attachment, if the recording has one: of the first segment that
    /// has a summary (a killed run's segment has none; every segment attaches the scene).
    pub fn scene_json(&self) -> Result<Option<Vec<u8>>, ReadError> {
        let last = self.segments.len() - 1;
        for (k, s) in self.segments.iter().enumerate() {
            let summary = match mcap::Summary::read(&s.buf) {
                Ok(Some(summary)) => summary,
                Ok(None) => continue,
                Err(_) if k < last => continue,
                Err(e) => return Err(s.bad(e)),
            };
            for idx in &summary.attachment_indexes {
                if idx.name == "scene.json" {
                    let a = mcap::read::attachment(&s.buf, idx).map_err(|e| s.bad(e))?;
                    return Ok(Some(a.data.into_owned()));
                }
            }
        }
        Ok(None)
    }
}

/// Whether `topic` is a channel this version writes.
pub fn known_topic(topic: &str) -> bool {
    CHANNELS.iter().any(|c| c.0 == topic)
}
