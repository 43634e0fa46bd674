//! The stock `liggghts` binary as a child process, driven over its stdin.
//!
//! A tokio::process child with its stdout and stderr read as two line streams, on the
//! current-thread runtime both engine drivers share ([`runtime`]): a command batch
//! ([`Driver::send`], async) writes the batch and selects over both streams, a tokio::time
//! deadline and the run's shutdown future (`crate::run::interruption`, as [`OnSignal`] says)
//! until the marker line it ends with. The exchange loop awaits it inside the one `block_on`
//! of an exchange step (engine.rs); [`Driver::command`] is the same as a `block_on` of its
//! own, deaf to signals, for the commands around the loop (start, checkpoints, the final
//! contacts). LIGGGHTS prints only while it works on a batch, so reading during the batch
//! drains both pipes and it never blocks on a full one. Any line starting with `ERROR`, the
//! child's exit (both streams closed), or silence longer than the timeout ends the wait with
//! an error; dropping the driver kills the child's process group and every process below it
//! (mpirun's ranks, which Open MPI 4 puts in groups of their own) and reaps the child, so
//! none is left behind. Being its own group, LIGGGHTS does not get the terminal's Ctrl-C:
//! SIGINT or SIGTERM during a chunk kills it at once (its state since the last dump is lost)
//! and the run ends "interrupted" with the outputs written so far.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader, Lines};
use tokio::process::{Child, ChildStderr, ChildStdin, ChildStdout};
use tokio::runtime::Runtime;

use super::error::{Engine, EngineError, Failure, Fault};
use super::liggghts::tail_lines;

pub struct Driver {
    rt: &'static Runtime,
    child: Child,
    pid: u32,
    stdin: Option<ChildStdin>,
    out: Lines<BufReader<ChildStdout>>,
    err: Lines<BufReader<ChildStderr>>,
    /// stdout, stderr still open.
    open: [bool; 2],
    log: PathBuf,
    /// The longest silence tolerated while LIGGGHTS works.
    pub timeout: Duration,
    /// Recent screen lines, for error messages.
    recent: Vec<String>,
}

/// How long LIGGGHTS may stay silent: `$BRIDGE_EXTERNAL_TIMEOUT` seconds, default 60.
pub fn default_timeout() -> Duration {
    let secs = std::env::var("BRIDGE_EXTERNAL_TIMEOUT")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .unwrap_or(60.0);
    Duration::from_secs_f64(secs)
}

/// The runtime both engine drivers share: current-thread (each wait runs on the caller's
/// thread, inside `block_on`), with timers and child processes; made at its first use.
pub fn runtime() -> Result<&'static Runtime, EngineError> {
    static RT: std::sync::OnceLock<Runtime> = std::sync::OnceLock::new();
    if let Some(rt) = RT.get() {
        return Ok(rt);
    }
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()
        .map_err(EngineError::Runtime)?;
    Ok(RT.get_or_init(|| rt))
}

/// How an engine's wait answers SIGINT or SIGTERM (`crate::run::interruption`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OnSignal {
    /// Not at all: the commands around the exchange loop (start, checkpoints, the end).
    Deaf,
    /// The engine is killed this long after the signal (zero: at once), unless it answers
    /// first.
    KillAfter(Duration),
}

impl OnSignal {
    /// A LIGGGHTS chunk: its state mid-chunk cannot be kept, so nothing is gained by waiting.
    pub const AT_ONCE: OnSignal = OnSignal::KillAfter(Duration::ZERO);
    /// The short rest of an exchange once its chunk is done (a fluid step, `next`): finished
    /// within this grace, the exchange leaves both engines at a state a checkpoint can keep.
    pub const GRACE: OnSignal = OnSignal::KillAfter(Duration::from_secs(3));

    /// Resolves when the engine is to be killed; never for [`OnSignal::Deaf`].
    pub async fn due(self) {
        match self {
            OnSignal::Deaf => std::future::pending().await,
            OnSignal::KillAfter(grace) => {
                crate::run::interruption().await;
                tokio::time::sleep(grace).await;
            }
        }
    }
}

/// What one wait on the streams ended with.
enum Next {
    Line(String),
    /// Both streams closed: the child is gone.
    Closed,
    Silent,
    /// SIGINT or SIGTERM, as [`OnSignal`] says.
    Signalled,
}

/// The next line of either stream within `timeout`, unless a signal comes first.
async fn next_line(
    out: &mut Lines<BufReader<ChildStdout>>,
    err: &mut Lines<BufReader<ChildStderr>>,
    open: &mut [bool; 2],
    timeout: Duration,
    on: OnSignal,
) -> Next {
    let deadline = tokio::time::sleep(timeout);
    tokio::pin!(deadline);
    let signalled = on.due();
    tokio::pin!(signalled);
    loop {
        if !open[0] && !open[1] {
            return Next::Closed;
        }
        tokio::select! {
            _ = &mut signalled => return Next::Signalled,
            l = out.next_line(), if open[0] => match l {
                Ok(Some(l)) => return Next::Line(l),
                _ => open[0] = false,
            },
            l = err.next_line(), if open[1] => match l {
                Ok(Some(l)) => return Next::Line(l),
                _ => open[1] = false,
            },
            _ = &mut deadline => return Next::Silent,
        }
    }
}

impl Driver {
    /// Starts `exe` in `dir` on `ranks` MPI ranks (under `mpirun` for more than one, hosts
    /// from `hostfile`; rank 0 reads the commands), under `stdbuf -oL` when available so
    /// that an aborting LIGGGHTS still shows its ERROR line, logging to `log`.
    pub fn start(
        exe: &Path,
        dir: &Path,
        log: &Path,
        ranks: usize,
        hostfile: Option<&Path>,
    ) -> Result<Self, EngineError> {
        let mut cmd = match super::liggghts::find_on_path("stdbuf") {
            Some(stdbuf) => {
                let mut c = super::mpi::command(&stdbuf, ranks, hostfile, &[]);
                c.arg("-oL").arg("-eL").arg(exe);
                c
            }
            None => super::mpi::command(exe, ranks, hostfile, &[]),
        };
        cmd.arg("-echo")
            .arg("log")
            .arg("-log")
            .arg(log)
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let mut cmd = tokio::process::Command::from(cmd);
        cmd.process_group(0);
        let rt = runtime()?;
        let mut child =
            rt.block_on(async { cmd.spawn() })
                .map_err(|source| EngineError::Spawn {
                    engine: Engine::Liggghts,
                    exe: exe.to_path_buf(),
                    source,
                })?;
        super::groups::started(child.id().unwrap_or(0));
        let out = BufReader::new(child.stdout.take().expect("piped stdout")).lines();
        let err = BufReader::new(child.stderr.take().expect("piped stderr")).lines();
        Ok(Self {
            pid: child.id().unwrap_or(0),
            stdin: child.stdin.take(),
            rt,
            child,
            out,
            err,
            open: [true, true],
            log: log.to_path_buf(),
            timeout: default_timeout(),
            recent: Vec::new(),
        })
    }

    pub fn pid(&self) -> u32 {
        self.pid
    }

    /// The error: what went wrong (and which rank, when mpirun or /proc says), then
    /// LIGGGHTS' last lines.
    async fn fail(&mut self, fault: Fault) -> EngineError {
        // Give an aborting LIGGGHTS a moment to finish its log.
        let (out, err, open) = (&mut self.out, &mut self.err, &mut self.open);
        let mut late = Vec::new();
        let quick = Duration::from_millis(300);
        while let Next::Line(l) = next_line(out, err, open, quick, OnSignal::Deaf).await {
            late.push(l);
        }
        for l in late {
            self.remember(l);
        }
        let stopped = super::mpi::stopped_ranks(self.pid);
        self.stop().await;
        let mut tail = tail_lines(&self.log, 6);
        if tail.is_empty() {
            tail = self.recent.join("\n");
        }
        let (rank, ranks) =
            super::mpi::failed_ranks(&stopped, self.recent.iter().map(String::as_str));
        Failure {
            engine: Engine::Liggghts,
            fault,
            rank,
            ranks,
            log: self.log.clone(),
            tail,
        }
        .into()
    }

    fn remember(&mut self, l: String) {
        self.recent.push(l);
        if self.recent.len() > 12 {
            self.recent.remove(0);
        }
    }

    /// Sends commands and waits until LIGGGHTS prints `marker` as a line of its own (a
    /// `block_on` of [`Driver::send`], deaf to signals).
    pub fn command(&mut self, commands: &str, marker: &str) -> Result<(), EngineError> {
        self.command_output(commands, marker).map(|_| ())
    }

    /// [`Driver::command`], returning the lines LIGGGHTS printed before the marker.
    pub fn command_output(
        &mut self,
        commands: &str,
        marker: &str,
    ) -> Result<Vec<String>, EngineError> {
        let rt = self.rt;
        rt.block_on(self.send(commands, marker, OnSignal::Deaf))
    }

    /// Sends commands and waits until LIGGGHTS prints `marker`, returning the lines printed
    /// before it. A signal (as `on` says) kills LIGGGHTS: [`EngineError::Interrupted`].
    pub async fn send(
        &mut self,
        commands: &str,
        marker: &str,
        on: OnSignal,
    ) -> Result<Vec<String>, EngineError> {
        let text = format!("{commands}\nprint \"{marker}\"\n");
        let sent = match self.stdin.as_mut() {
            // A short batch into a pipe LIGGGHTS reads between batches: no wait to bound.
            Some(s) => match s.write_all(text.as_bytes()).await {
                Ok(()) => s.flush().await,
                Err(e) => Err(e),
            },
            None => Err(std::io::Error::other("stdin closed")),
        };
        if let Err(e) = sent {
            let status = self.child.try_wait().ok().flatten();
            let why = format!(
                "{e}{}",
                status.map(|s| format!(", {s}")).unwrap_or_default()
            );
            return Err(self.fail(Fault::StoppedTakingCommands(why)).await);
        }
        let mut printed = Vec::new();
        loop {
            let (out, err, open) = (&mut self.out, &mut self.err, &mut self.open);
            match next_line(out, err, open, self.timeout, on).await {
                Next::Line(l) => {
                    if l.trim() == marker {
                        return Ok(printed);
                    }
                    let error = l.trim_start().starts_with("ERROR");
                    printed.push(l.clone());
                    self.remember(l.clone());
                    if error {
                        return Err(self.fail(Fault::Reported(l.trim().to_string())).await);
                    }
                }
                Next::Closed => {
                    let status = self.child.wait().await.ok();
                    let why = status.map_or_else(|| "unknown status".into(), |s| s.to_string());
                    return Err(self.fail(Fault::Exited(why)).await);
                }
                Next::Silent => {
                    let secs = self.timeout.as_secs_f64();
                    return Err(self.fail(Fault::Silent(secs)).await);
                }
                Next::Signalled => {
                    self.stop().await;
                    return Err(EngineError::Interrupted(Engine::Liggghts));
                }
            }
        }
    }

    /// Ends LIGGGHTS normally (`quit`), killing it if it does not exit within 5 s.
    pub fn finish(mut self) {
        let (stdin, child) = (self.stdin.take(), &mut self.child);
        let exited = self.rt.block_on(async {
            if let Some(mut s) = stdin {
                let _ = s.write_all(b"quit\n").await;
                let _ = s.flush().await;
            }
            tokio::time::timeout(Duration::from_secs(5), child.wait()).await
        });
        if !matches!(exited, Ok(Ok(_))) {
            self.kill();
        }
    }

    /// Kills LIGGGHTS and whatever it started (its own process group and every process
    /// below it: mpirun's ranks too), and reaps it.
    async fn stop(&mut self) {
        self.stdin.take();
        if let Ok(None) = self.child.try_wait() {
            super::liggghts::kill_group_of(self.pid);
            let _ = self.child.start_kill();
        }
        let _ = self.child.wait().await;
    }

    /// [`Driver::stop`] outside the runtime.
    fn kill(&mut self) {
        let rt = self.rt;
        rt.block_on(self.stop());
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        self.kill();
        super::groups::ended(self.pid);
    }
}
