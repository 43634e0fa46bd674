//! Where the recorder's messages go: the MCAP writer, here or on a thread of its own
//! ([`crate::output::background`]).
//!
//! Encoding the messages as JSON (every f64 printed to round-trip) and handing them to the
//! MCAP writer took about a quarter of a consolidation run's CPU on the thread that steps
//! the solver. On more than one thread the recorder builds each message (copying the data
//! out of the solver) and the [`Sink`]'s thread encodes and writes them, in the order given:
//! the file is the same as when written here. At most [`QUEUED`] messages wait.
//! [`Sink::sync`] (a checkpoint) returns once every message so far is in a closed chunk
//! handed to the file; [`Sink::finish`] writes the rest and the summary.

use std::fs::File;
use std::io::BufWriter;

use mcap::records::MessageHeader;

use crate::output::background::Background;

pub type Mcap = mcap::Writer<BufWriter<File>>;

/// A message's encoding into the buffer given (empty), done where the message is written.
pub type Encode = Box<dyn FnOnce(&mut Vec<u8>) -> serde_json::Result<()> + Send>;

/// Messages that may wait for the thread (a few outputs' worth).
const QUEUED: usize = 64;

/// An MCAP error as an I/O error naming the file.
pub(super) fn err(e: mcap::McapError) -> std::io::Error {
    std::io::Error::other(format!("run.mcap: {e}"))
}

/// The MCAP writer and the buffer the messages are encoded into, kept from one message to
/// the next: a fluid fields message is about a megabyte of JSON, and a fresh vector grew
/// to it by doubling, copying it about twice over.
struct Writer {
    mcap: Mcap,
    buf: Vec<u8>,
}

/// Closes the current chunk, so that a run killed after this keeps every message so far.
fn close_chunk(out: &mut Writer) -> std::io::Result<()> {
    out.mcap.flush().map_err(err)
}

pub struct Sink(Background<Writer>);

impl Sink {
    /// On a thread of its own when the run has more than one.
    pub fn new(mcap: Mcap) -> Self {
        let out = Writer {
            mcap,
            buf: Vec::new(),
        };
        Sink(Background::new("mcap-writer", out, QUEUED))
    }

    pub fn message(&mut self, header: MessageHeader, encode: Encode) -> std::io::Result<()> {
        self.0.run(Box::new(move |out: &mut Writer| {
            out.buf.clear();
            encode(&mut out.buf).map_err(std::io::Error::other)?;
            out.mcap
                .write_to_known_channel(&header, &out.buf)
                .map_err(err)
        }))
    }

    /// Closes the current chunk (an output: a killed run keeps a readable recording).
    pub fn close_chunk(&mut self) -> std::io::Result<()> {
        self.0.run(Box::new(close_chunk))
    }

    /// Returns once every message so far is in the file's closed chunks.
    pub fn sync(&mut self) -> std::io::Result<()> {
        self.close_chunk()?;
        self.0.sync()
    }

    /// Writes everything handed over, then the summary and index records.
    pub fn finish(self) -> std::io::Result<()> {
        self.0.finish()?.mcap.finish().map(|_| ()).map_err(err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A recording of `n` messages written through a sink made on `threads` threads.
    fn record(path: &std::path::Path, threads: usize, n: u32) -> std::io::Result<()> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(std::io::Error::other)?;
        pool.install(|| {
            let file = BufWriter::new(File::create(path)?);
            let mut out = mcap::WriteOptions::new()
                .compression(Some(mcap::Compression::Zstd))
                .create(file)
                .map_err(err)?;
            let sid = out.add_schema("s", "jsonschema", b"{}").map_err(err)?;
            let cid = out
                .add_channel(sid, "/t", "json", &BTreeMap::new())
                .map_err(err)?;
            let mut sink = Sink::new(out);
            assert_eq!(sink.0.threaded(), threads > 1);
            for k in 0..n {
                let header = MessageHeader {
                    channel_id: cid,
                    sequence: k,
                    log_time: u64::from(k),
                    publish_time: u64::from(k),
                };
                let x = [f64::from(k) / 3.0; 50];
                sink.message(
                    header,
                    Box::new(move |buf| serde_json::to_writer(buf, &x.to_vec())),
                )?;
                if k % 10 == 9 {
                    sink.close_chunk()?;
                }
                if k == n / 2 {
                    sink.sync()?;
                }
            }
            sink.finish()
        })
    }

    #[test]
    fn the_writing_thread_makes_the_same_file_as_writing_here() {
        let dir = tempfile::tempdir().unwrap();
        let (here, there) = (dir.path().join("1.mcap"), dir.path().join("2.mcap"));
        record(&here, 1, 500).unwrap();
        record(&there, 2, 500).unwrap();
        let (a, b) = (
            std::fs::read(&here).unwrap(),
            std::fs::read(&there).unwrap(),
        );
        assert!(a.len() > 1000, "a real recording: {} bytes", a.len());
        assert!(a == b, "the same bytes in the same order");
    }

    #[test]
    fn a_failed_message_is_reported_by_a_later_call() {
        let dir = tempfile::tempdir().unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| {
            let file = BufWriter::new(File::create(dir.path().join("x.mcap")).unwrap());
            let out = mcap::WriteOptions::new().create(file).unwrap();
            let mut sink = Sink::new(out);
            // Channel 7 was never added: the writer refuses the message.
            let header = MessageHeader {
                channel_id: 7,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            };
            sink.message(
                header,
                Box::new(|buf| {
                    buf.extend_from_slice(b"{}");
                    Ok(())
                }),
            )
            .unwrap();
            let e = sink.sync().expect_err("the unknown channel is reported");
            assert!(e.to_string().contains("run.mcap"), "{e}");
        });
    }
}
