//! Where the recorder's messages go: the MCAP writer, here or on a thread of its own.
//!
//! Encoding the messages as JSON (every f64 printed to round-trip) and handing them to the
//! MCAP writer took about a quarter of a consolidation run's CPU on the thread that steps
//! the solver. On more than one thread the recorder builds each message (copying the data
//! out of the solver) and a [`Sink`] thread encodes and writes them, in the order given:
//! the file is the same as when written here. At most [`QUEUED`] messages wait.
//!
//! Nothing is lost: [`Sink::sync`] (a checkpoint) returns once every message so far is in
//! a closed chunk handed to the file, [`Sink::finish`] writes the rest and the summary, and
//! dropping the sink (a run ended by a panic) waits for the thread too. A failure is
//! reported by the next call; the messages after it are dropped, as a failed write loses
//! them when written here.

use std::fs::File;
use std::io::BufWriter;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use mcap::records::MessageHeader;

pub type Mcap = mcap::Writer<BufWriter<File>>;

/// A message's encoding, done where the message is written.
pub type Encode = Box<dyn FnOnce() -> serde_json::Result<Vec<u8>> + Send>;

/// Messages that may wait for the thread (a few outputs' worth).
const QUEUED: usize = 64;

enum Job {
    Message(MessageHeader, Encode),
    /// Close the current chunk (an output: a killed run keeps a readable recording).
    CloseChunk,
    /// Answered once everything before it is done.
    Sync(SyncSender<()>),
}

fn err(e: mcap::McapError) -> std::io::Error {
    std::io::Error::other(format!("run.mcap: {e}"))
}

fn write(out: &mut Mcap, header: &MessageHeader, encode: Encode) -> std::io::Result<()> {
    let data = encode().map_err(std::io::Error::other)?;
    out.write_to_known_channel(header, &data).map_err(err)
}

fn run(out: &mut Mcap, job: Job) -> std::io::Result<()> {
    match job {
        Job::Message(h, e) => write(out, &h, e),
        Job::CloseChunk => out.flush().map_err(err),
        Job::Sync(done) => {
            let r = out.flush().map_err(err);
            let _ = done.send(());
            r
        }
    }
}

/// The thread: every job in order until the first failure (then only the answers).
fn serve(mut out: Mcap, rx: Receiver<Job>, failed: SyncSender<std::io::Error>) -> Mcap {
    let mut ok = true;
    for job in rx {
        match job {
            Job::Sync(done) if !ok => {
                let _ = done.send(());
            }
            _ if !ok => {}
            job => {
                if let Err(e) = run(&mut out, job) {
                    ok = false;
                    let _ = failed.try_send(e);
                }
            }
        }
    }
    out
}

/// The writing thread; dropping it waits for it (everything handed over is written).
pub(super) struct Thread {
    tx: Option<SyncSender<Job>>,
    failed: Receiver<std::io::Error>,
    handle: Option<JoinHandle<Mcap>>,
}

impl Thread {
    /// Lets the thread finish what it has and takes its writer back.
    fn join(&mut self) -> std::io::Result<Mcap> {
        drop(self.tx.take());
        let out = self
            .handle
            .take()
            .ok_or_else(|| std::io::Error::other("run.mcap: the recording thread was joined"))?
            .join()
            .map_err(|_| std::io::Error::other("run.mcap: the recording thread failed"))?;
        match self.failed.try_recv() {
            Ok(e) => Err(e),
            Err(_) => Ok(out),
        }
    }
}

impl Drop for Thread {
    fn drop(&mut self) {
        let _ = self.join();
    }
}

pub enum Sink {
    Here(Box<Mcap>),
    Thread(Thread),
    /// The thread could not be started (the writer went with it).
    Lost,
}

fn lost() -> std::io::Error {
    std::io::Error::other("run.mcap: the recording thread did not start")
}

impl Sink {
    /// On a thread of its own when the run has more than one.
    pub fn new(out: Mcap) -> Self {
        if rayon::current_num_threads() <= 1 {
            return Sink::Here(Box::new(out));
        }
        let (tx, rx) = sync_channel(QUEUED);
        let (fail_tx, failed) = sync_channel(1);
        match std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || serve(out, rx, fail_tx))
        {
            Ok(handle) => Sink::Thread(Thread {
                tx: Some(tx),
                failed,
                handle: Some(handle),
            }),
            Err(_) => Sink::Lost,
        }
    }

    fn send(&mut self, job: Job) -> std::io::Result<()> {
        match self {
            Sink::Here(out) => run(out, job),
            Sink::Lost => Err(lost()),
            Sink::Thread(t) => {
                if let Ok(e) = t.failed.try_recv() {
                    return Err(e);
                }
                let stopped = || std::io::Error::other("run.mcap: the recording thread stopped");
                t.tx.as_ref()
                    .ok_or_else(stopped)?
                    .send(job)
                    .map_err(|_| stopped())
            }
        }
    }

    pub fn message(&mut self, header: MessageHeader, encode: Encode) -> std::io::Result<()> {
        self.send(Job::Message(header, encode))
    }

    pub fn close_chunk(&mut self) -> std::io::Result<()> {
        self.send(Job::CloseChunk)
    }

    /// Returns once every message so far is in the file's closed chunks.
    pub fn sync(&mut self) -> std::io::Result<()> {
        let (done, wait) = sync_channel(1);
        self.send(Job::Sync(done))?;
        if let Sink::Thread(t) = self {
            let _ = wait.recv();
            if let Ok(e) = t.failed.try_recv() {
                return Err(e);
            }
        }
        Ok(())
    }

    /// Writes everything handed over, then the summary and index records.
    pub fn finish(self) -> std::io::Result<()> {
        let mut out = match self {
            Sink::Here(out) => *out,
            Sink::Lost => return Err(lost()),
            Sink::Thread(mut t) => t.join()?,
        };
        out.finish().map(|_| ()).map_err(err)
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
            assert_eq!(matches!(sink, Sink::Thread(_)), threads > 1);
            for k in 0..n {
                let header = MessageHeader {
                    channel_id: cid,
                    sequence: k,
                    log_time: u64::from(k),
                    publish_time: u64::from(k),
                };
                let x = [f64::from(k) / 3.0; 50];
                sink.message(header, Box::new(move || serde_json::to_vec(&x.to_vec())))?;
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
            sink.message(header, Box::new(|| Ok(b"{}".to_vec())))
                .unwrap();
            let e = sink.sync().expect_err("the unknown channel is reported");
            assert!(e.to_string().contains("run.mcap"), "{e}");
        });
    }
}
