//! bridgeInterFoam as a child process stepped through two FIFOs with raw float64 files (the
//! protocol of openfoam-case-templates/PROTOCOL.md), serial or on MPI ranks.
//!
//! tokio on the current-thread runtime both engine drivers share: the solver is a tokio::process child
//! in a process group of its own, the FIFOs are tokio pipes (created with nix's mkfifo), and
//! a fluid step ([`FoamDriver::step`], async, awaited inside the exchange step's one
//! `block_on`) selects over the answer line, the child's exit, a tokio::time deadline and
//! the run's shutdown future. A crash, an `error` line, or silence beyond the timeout ends
//! the exchange with an error that names OpenFOAM (and the rank, when mpirun or /proc says
//! which) and quotes its log; SIGINT or SIGTERM lets a step in progress finish within
//! [`OnSignal::GRACE`] (as the exchange loop asks) and kills the solver after that (its
//! fields of that step lost, nothing reconstructed); dropping the driver kills the group and every process below it (mpirun's
//! ranks).
//!
//! Decomposed, each rank reads and writes its own cells' files in exchange/processor<N>:
//! bridge cuts its global fields into the ranks' parts and joins their answers (the
//! decomposition of [`Decomposition`]); that and the coupling itself stay serial in bridge.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader, Lines};
use tokio::net::unix::pipe;
use tokio::process::Child;
use tokio::runtime::Runtime;

use native_solver::coupling::exchange::CellFields;
use native_solver::Vec3;

mod files;

use files::{flat, make_fifos, put, read_f64};

use super::driver::OnSignal;
use super::error::{Engine, EngineError, Failure, Fault};
use super::liggghts::tail_lines;
use super::mpi::Decomposition;
use super::openfoam::{run_tool, FoamSetup};

/// bridgeInterFoam running on a case, one fluid step per exchange.
pub struct FoamDriver {
    rt: &'static Runtime,
    child: Child,
    pid: u32,
    to_foam: Option<pipe::Sender>,
    from_foam: Option<Lines<BufReader<pipe::Receiver>>>,
    exchange: PathBuf,
    log: PathBuf,
    cells: usize,
    pub timeout: Duration,
    /// The ranks' cells of a decomposed case (None: serial).
    decomposition: Option<Decomposition>,
    case: PathBuf,
    env: Vec<(String, String)>,
    /// Seconds bridge spent writing and reading the exchange files (cutting the fields into
    /// the ranks' parts and joining them included).
    pub seconds_files: f64,
    /// The solver failed (and was killed): nothing to reconstruct.
    failed: bool,
}

/// What one wait for the solver ended with.
enum Answer {
    Line(String),
    Gone(Fault),
    Silent,
    Signalled,
}

impl FoamDriver {
    /// Starts the solver on `case` with the initial void fraction `eps0`, on `ranks` MPI
    /// ranks (a case [`super::openfoam::decompose`]d for as many) on the hosts of `hostfile`.
    pub fn start(
        setup: &FoamSetup,
        case: &Path,
        log: &Path,
        eps0: &[f64],
        ranks: usize,
        hostfile: Option<&Path>,
    ) -> Result<Self, EngineError> {
        let exchange = make_fifos(case)?;
        let decomposition = match ranks {
            0 | 1 => None,
            n => Some(Decomposition::read(case, n, eps0.len())?),
        };
        put(
            &exchange,
            decomposition.as_ref(),
            "voidfraction.bin",
            eps0,
            1,
        )
        .map_err(|source| EngineError::Write {
            what: "exchange files",
            source,
        })?;
        let logf = std::fs::File::create(log).map_err(EngineError::file(log))?;
        let log_too = logf.try_clone().map_err(EngineError::file(log))?;
        let names: Vec<&str> = setup.env.iter().map(|(k, _)| k.as_str()).collect();
        let mut cmd = super::mpi::command(&setup.solver, ranks, hostfile, &names);
        cmd.arg("-case")
            .arg(case)
            .arg("-exchangeDir")
            .arg(&exchange);
        if decomposition.is_some() {
            cmd.arg("-parallel");
        }
        cmd.envs(setup.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
            .stdin(Stdio::null())
            .stdout(Stdio::from(log_too))
            .stderr(Stdio::from(logf));
        let mut cmd = tokio::process::Command::from(cmd);
        cmd.process_group(0);
        let rt = super::driver::runtime()?;
        let child = rt
            .block_on(async { cmd.spawn() })
            .map_err(|source| EngineError::Spawn {
                engine: Engine::OpenFoam,
                exe: setup.solver.clone(),
                source,
            })?;
        super::groups::started(child.id().unwrap_or(0));
        let mut d = Self {
            pid: child.id().unwrap_or(0),
            rt,
            child,
            to_foam: None,
            from_foam: None,
            exchange,
            log: log.to_path_buf(),
            cells: eps0.len(),
            timeout: super::driver::default_timeout(),
            decomposition,
            case: case.to_path_buf(),
            env: setup.env.clone(),
            seconds_files: 0.0,
            failed: false,
        };
        d.open_pipes()?;
        Ok(d)
    }

    /// Opens to_foam once the solver reads it (an open for writing fails with ENXIO until
    /// then), watching the child meanwhile, then from_foam (read-write, so that it never
    /// reads as ended before the solver opens it; the child's exit tells of a crash).
    fn open_pipes(&mut self) -> Result<(), EngineError> {
        let to = self.exchange.join("to_foam");
        let start = Instant::now();
        let (rt, child) = (&self.rt, &mut self.child);
        let sender = rt.block_on(async {
            loop {
                match pipe::OpenOptions::new().open_sender(&to) {
                    Ok(s) => return Ok(s),
                    Err(e) if e.raw_os_error() == Some(nix::libc::ENXIO) => {}
                    Err(e) => return Err(Fault::OpenPipe(e)),
                }
                if let Ok(Some(s)) = child.try_wait() {
                    return Err(Fault::ExitedStarting(s.to_string()));
                }
                if start.elapsed() > self.timeout {
                    return Err(Fault::NoPipe);
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        });
        let sender = match sender {
            Ok(s) => s,
            Err(e) => {
                let rt = self.rt;
                return Err(rt.block_on(self.fail(e)));
            }
        };
        let from = self.exchange.join("from_foam");
        let receiver = {
            let _guard = self.rt.enter();
            pipe::OpenOptions::new()
                .read_write(true)
                .open_receiver(&from)
                .map_err(EngineError::AnswerPipe)?
        };
        self.to_foam = Some(sender);
        self.from_foam = Some(BufReader::new(receiver).lines());
        Ok(())
    }

    pub fn pid(&self) -> u32 {
        self.pid
    }

    async fn fail(&mut self, fault: Fault) -> EngineError {
        tokio::time::sleep(Duration::from_millis(100)).await;
        let stopped = super::mpi::stopped_ranks(self.pid);
        self.failed = true;
        self.stop().await;
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        let (rank, ranks) = super::mpi::failed_ranks(&stopped, log.lines());
        Failure {
            engine: Engine::OpenFoam,
            fault,
            rank,
            ranks,
            log: self.log.clone(),
            tail: tail_lines(&self.log, 8),
        }
        .into()
    }

    /// Sends `step K` and waits for the answer `done K`; a signal (as `on` says) kills the
    /// solver: [`EngineError::Interrupted`].
    async fn send_and_wait(&mut self, k: u64, on: OnSignal) -> Result<(), EngineError> {
        let child = &mut self.child;
        let (to, from) = (self.to_foam.as_mut(), self.from_foam.as_mut());
        let (Some(to), Some(from)) = (to, from) else {
            return Err(self.fail(Fault::NotRunning).await);
        };
        let line = format!("step {k}\n");
        let timeout = self.timeout;
        let answer = async {
            if to.write_all(line.as_bytes()).await.is_err() {
                // A solver that died between two steps closed its end of the FIFO.
                let why = match child.wait().await {
                    Ok(s) => Fault::Exited(s.to_string()),
                    Err(e) => Fault::StoppedTakingCommands(e.to_string()),
                };
                return Answer::Gone(why);
            }
            let deadline = tokio::time::sleep(timeout);
            tokio::pin!(deadline);
            let signalled = on.due();
            tokio::pin!(signalled);
            loop {
                tokio::select! {
                    biased;
                    _ = &mut signalled => return Answer::Signalled,
                    l = from.next_line() => match l {
                        Ok(Some(l)) if l.trim().is_empty() => continue,
                        Ok(Some(l)) => return Answer::Line(l),
                        _ => return Answer::Gone(Fault::ClosedPipe),
                    },
                    s = child.wait() => return Answer::Gone(Fault::Exited(
                        s.map(|s| s.to_string()).unwrap_or_else(|_| "unknown status".into())
                    )),
                    _ = &mut deadline => return Answer::Silent,
                }
            }
        }
        .await;
        let fault = match answer {
            Answer::Line(l) if l.trim() == format!("done {k}") => return Ok(()),
            Answer::Line(l) => match l.trim().strip_prefix("error") {
                Some(e) => Fault::Reported(e.trim().to_string()),
                None => Fault::Answered {
                    line: l.trim().to_string(),
                    step: k,
                },
            },
            Answer::Gone(why) => why,
            Answer::Silent => Fault::Silent(self.timeout.as_secs_f64()),
            Answer::Signalled => {
                // Its time folders are those it wrote before: nothing to reconstruct.
                self.failed = true;
                self.stop().await;
                return Err(EngineError::Interrupted(Engine::OpenFoam));
            }
        };
        Err(self.fail(fault).await)
    }

    /// One fluid step with the given cell fields; returns U, p, p_rgh, alpha. A `block_on`
    /// of [`FoamDriver::step_on`], deaf to signals.
    pub fn step(
        &mut self,
        k: u64,
        eps: &[f64],
        ksl: &[f64],
        us: &[Vec3],
        f_exp: &[Vec3],
    ) -> Result<CellFields, EngineError> {
        let rt = self.rt;
        rt.block_on(self.step_on(k, eps, ksl, us, f_exp, OnSignal::Deaf))
    }

    /// [`FoamDriver::step`] as a wait of the exchange loop: a signal kills the solver as
    /// `on` says (the loop gives it [`OnSignal::GRACE`] to finish the step).
    pub async fn step_on(
        &mut self,
        k: u64,
        eps: &[f64],
        ksl: &[f64],
        us: &[Vec3],
        f_exp: &[Vec3],
        on: OnSignal,
    ) -> Result<CellFields, EngineError> {
        let io = |source| EngineError::Write {
            what: "exchange files",
            source,
        };
        let t = Instant::now();
        self.put("voidfraction.bin", eps, 1).map_err(io)?;
        self.put("Ksl.bin", ksl, 1).map_err(io)?;
        self.put("Us.bin", &flat(us), 3).map_err(io)?;
        self.put("fExp.bin", &flat(f_exp), 3).map_err(io)?;
        self.seconds_files += t.elapsed().as_secs_f64();
        self.send_and_wait(k, on).await?;
        let t = Instant::now();
        let u = self.get("U.bin", 3)?;
        let fields = CellFields {
            u: u.chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect(),
            p: self.get("p.bin", 1)?,
            p_rgh: self.get("p_rgh.bin", 1)?,
            alpha: self.get("alpha.bin", 1)?,
        };
        self.seconds_files += t.elapsed().as_secs_f64();
        Ok(fields)
    }

    fn put(&self, name: &str, global: &[f64], width: usize) -> std::io::Result<()> {
        put(
            &self.exchange,
            self.decomposition.as_ref(),
            name,
            global,
            width,
        )
    }

    /// Reads a global field of `width` values per cell, joining the ranks' parts.
    fn get(&self, name: &str, width: usize) -> Result<Vec<f64>, EngineError> {
        let Some(d) = &self.decomposition else {
            return read_f64(&self.exchange.join(name), width * self.cells);
        };
        let parts: Result<Vec<Vec<f64>>, EngineError> = d
            .cells
            .iter()
            .enumerate()
            .map(|(r, c)| {
                let p = self.exchange.join(format!("processor{r}/{name}"));
                read_f64(&p, width * c.len())
            })
            .collect();
        Ok(d.gather(&parts?, width))
    }

    /// Ends the solver (`stop`), killing it if it does not exit within 10 s. A decomposed
    /// case is then reconstructed (reconstructPar, the fields of the last time in
    /// `case`/TIME as a serial run writes them); Err says why that failed.
    pub fn finish(mut self) -> Result<(), EngineError> {
        let (to, child) = (self.to_foam.take(), &mut self.child);
        let exited = self.rt.block_on(async {
            if let Some(mut f) = to {
                let _ = f.write_all(b"stop\n").await;
            }
            tokio::time::timeout(Duration::from_secs(10), child.wait()).await
        });
        if !matches!(exited, Ok(Ok(_))) {
            self.failed = true;
            self.kill();
        }
        if self.decomposition.is_none() || self.failed {
            return Ok(());
        }
        let setup = FoamSetup {
            solver: PathBuf::new(),
            env: std::mem::take(&mut self.env),
        };
        run_tool(&setup, &self.case, "reconstructPar", &["-latestTime"])
    }

    /// Kills the solver and whatever it started (mpirun's ranks too), and reaps it.
    async fn stop(&mut self) {
        self.to_foam.take();
        if let Ok(None) = self.child.try_wait() {
            super::liggghts::kill_group_of(self.pid);
            let _ = self.child.start_kill();
        }
        let _ = self.child.wait().await;
    }

    /// [`FoamDriver::stop`] outside the runtime.
    fn kill(&mut self) {
        let rt = self.rt;
        rt.block_on(self.stop());
    }
}

impl Drop for FoamDriver {
    fn drop(&mut self) {
        self.kill();
        super::groups::ended(self.pid);
    }
}
