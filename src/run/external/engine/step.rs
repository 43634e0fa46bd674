//! One exchange step of an external run as one async fn on one `block_on` (issue 11: "the
//! exchange steps as one async loop"): the LIGGGHTS chunk, the dump read, and on a coupling
//! step the exchange (void fraction, bridgeInterFoam's step, the forces back with `next`).
//! Every wait selects over the engine's streams, its deadline and the run's shutdown future
//! (`crate::run::interruption`, fed by the SIGINT/SIGTERM handler): a signal during a chunk
//! kills LIGGGHTS at once (its state mid-chunk cannot be kept), one during the rest of an
//! exchange gives that [`OnSignal::GRACE`] to finish, so that the engines stop at a state
//! of their own. A child of [`super`], so that it reads the engine's private state.

use super::ExternalEngine;
use crate::run::engine::ExchangeSink;
use crate::run::error::RunError;
use crate::run::external::driver::{runtime, OnSignal};
use crate::run::external::dump;
use crate::run::external::error::{Engine as ErrEngine, EngineError};
use crate::run::external::exchange::COUPLING_VARS;

impl ExternalEngine {
    /// [`Self::run_chunk`] as a wait of the exchange loop: a signal (as `on` says) kills
    /// LIGGGHTS mid-chunk ([`EngineError::Interrupted`]), the state staying at the last dump.
    pub(super) async fn chunk(&mut self, commands: &str, on: OnSignal) -> Result<(), RunError> {
        let files = dump::DumpFiles::new(self.chunk, self.ranks.dem);
        let lg = self
            .lg
            .as_mut()
            .ok_or(EngineError::NotRunning(ErrEngine::Liggghts))?;
        let t = std::time::Instant::now();
        let r = lg
            .send(
                &format!("{commands}\n{}", files.command()),
                &format!("@bridge {}", self.chunk),
                on,
            )
            .await;
        self.seconds_liggghts += t.elapsed().as_secs_f64();
        r.inspect_err(|_| self.failed = true)?;
        let (step, atoms) = files.take(&self.work, self.names.len())?;
        self.atoms = atoms;
        self.atoms.steps = step;
        self.atoms.time = step as f64 * self.scene.time.dt;
        self.chunk += 1;
        Ok(())
    }

    /// [`Self::exchange`] as waits of the exchange loop: a signal kills the fluid step or
    /// `next` as `on` says (the loop gives them [`OnSignal::GRACE`] to finish).
    pub(super) async fn exchange_now(
        &mut self,
        sink: &mut dyn ExchangeSink,
        on: OnSignal,
    ) -> Result<(), RunError> {
        let Some(f) = &mut self.fluid else {
            return Ok(());
        };
        self.before = (
            std::mem::take(&mut f.handed),
            std::mem::take(&mut self.handed_ids),
        );
        f.exchange(self.exchanges, &self.atoms, &self.work, on)
            .await
            .inspect_err(|_| self.failed = true)?;
        self.handed_ids.clone_from(&self.atoms.id);
        self.exchanges += 1;
        let lg = self
            .lg
            .as_mut()
            .ok_or(EngineError::NotRunning(ErrEngine::Liggghts))?;
        let t = std::time::Instant::now();
        let r = lg
            .send(
                &format!("next {}", COUPLING_VARS.join(" ")),
                &format!("@bridge next {}", self.exchanges),
                on,
            )
            .await;
        self.seconds_liggghts += t.elapsed().as_secs_f64();
        r.inspect_err(|_| self.failed = true)?;
        self.publish(sink)
    }

    /// One exchange step as one async fn on one `block_on`: the LIGGGHTS chunk of `steps`,
    /// the dump read, the pour's particles due at its end, and when it ends on a coupling
    /// step the exchange (void fraction,
    /// bridgeInterFoam's step, the forces back). Every wait selects over the engine's
    /// streams, its deadline and the shutdown future; false: a signal stopped it, the
    /// engine that was working killed (its state since the last exchange is lost, so no
    /// checkpoint is written at this interruption: the last one stands).
    pub(super) fn exchange_step(
        &mut self,
        steps: u64,
        sink: &mut dyn ExchangeSink,
    ) -> Result<bool, RunError> {
        let r = runtime()?.block_on(async {
            let run = format!("run {steps} pre no post no");
            self.chunk(&run, OnSignal::AT_ONCE).await?;
            // The pour's particles due at this step, before its exchange.
            let due = self
                .placement
                .as_mut()
                .and_then(|p| p.commands(&self.atoms));
            if let Some(c) = due {
                self.chunk(&c, OnSignal::AT_ONCE).await?;
            }
            if self
                .interval()
                .is_some_and(|k| self.atoms.steps.is_multiple_of(k))
            {
                self.exchange_now(sink, OnSignal::GRACE).await?;
            }
            Ok(())
        });
        match r {
            Ok(()) => Ok(true),
            Err(RunError::Engine(EngineError::Interrupted(_))) => Ok(false),
            Err(e) => Err(e),
        }
    }
}
