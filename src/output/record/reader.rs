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

/// A recording held in memory.
pub struct Recording {
    path: PathBuf,
    buf: Vec<u8>,
}

impl Recording {
    /// Reads `path` (a run folder is taken to mean its run.mcap).
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        let path = if path.is_dir() {
            path.join("run.mcap")
        } else {
            path.to_path_buf()
        };
        let buf = std::fs::read(&path).map_err(|source| ReadError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(Self { path, buf })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn bad(&self, why: impl std::fmt::Display) -> ReadError {
        ReadError::Mcap {
            path: self.path.clone(),
            why: why.to_string(),
        }
    }

    /// Calls `f` with every message in the order they were written, decoded one at a time
    /// (a recording with the fields of every exchange does not fit in memory decoded).
    pub fn each<E: From<ReadError>>(
        &self,
        mut f: impl FnMut(Message) -> Result<(), E>,
    ) -> Result<(), E> {
        for m in mcap::MessageStream::new(&self.buf).map_err(|e| self.bad(e))? {
            let m = m.map_err(|e| self.bad(e))?;
            f(self.decode(&m.channel.topic, &m.data)?)?;
        }
        Ok(())
    }

    fn decode(&self, topic: &str, data: &[u8]) -> Result<Message, ReadError> {
        fn de<T: DeserializeOwned>(r: &Recording, topic: &str, d: &[u8]) -> Result<T, ReadError> {
            serde_json::from_slice(d).map_err(|source| ReadError::Message {
                path: r.path.clone(),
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

    /// The first message on `/run/info`.
    pub fn info(&self) -> Result<RunInfo, ReadError> {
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

    /// The `scene.json` attachment, if the recording has one.
    pub fn scene_json(&self) -> Result<Option<Vec<u8>>, ReadError> {
        let Some(summary) = mcap::Summary::read(&self.buf).map_err(|e| self.bad(e))? else {
            return Ok(None);
        };
        for idx in &summary.attachment_indexes {
            if idx.name == "scene.json" {
                let a = mcap::read::attachment(&self.buf, idx).map_err(|e| self.bad(e))?;
                return Ok(Some(a.data.into_owned()));
            }
        }
        Ok(None)
    }
}

/// Whether `topic` is a channel this version writes.
pub fn known_topic(topic: &str) -> bool {
    CHANNELS.iter().any(|c| c.0 == topic)
}
