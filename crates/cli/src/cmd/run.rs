//! `quadcog run`: one scenario through one model, streamed to a CSV.

use quadcog_harness::BuildPlant;
use std::num::NonZeroU64;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

use anyhow::Result;
use quadcog_harness::csv_name;
use quadcog_harness::{CsvRows, Sample, Step, simulate};
use quadcog_output::write_file;
use quadcog_plant::BodyState;

use crate::common::{Exit, INTERRUPTED, Invocation, POLLING, bar, load, out_dir, progress};

/// Run one scenario through one model; writes `DIR/MODEL-SCENARIO.csv`.
#[derive(clap::Args)]
pub struct Args {
    /// A shipped scenario name (see `quadcog scenarios`) or a TOML file.
    scenario: String,
    /// The model (main() offers the registry's).
    #[arg(long, default_value = "equations")]
    model: String,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Keep every Nth row (the first and the last always).
    #[arg(long, default_value_t = NonZeroU64::MIN)]
    every: NonZeroU64,
}

/// Rows a batch carries from the simulating thread to the writing one.
const ROW_BATCH: usize = 2048;
/// Batches in flight between the two threads: the memory a run holds
/// (8 x 2048 rows x 136 bytes, 2.2 MB) whatever its duration.
const BATCHES_IN_FLIGHT: usize = 8;

/// Streams the run's rows to the file: one thread simulates and hands the
/// rows it keeps over in batches, the calling thread formats and writes
/// them (the exact shortest round-trip text of every number costs more
/// than the simulation). Memory does not grow with the duration; a
/// divergence, an I/O error or Ctrl-C leaves no file.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    let Args { scenario, model, out, every } = args;
    let model = registry.parse(&model).map_err(anyhow::Error::msg)?;
    let scenario = load(&scenario, cx)?;
    crate::common::can_fly(&scenario, model)?;
    cx.within_budget(scenario.origin(), &format!("a run of {model}"), scenario.flight_steps(model))?;
    let staged = out_dir(&out)?;
    // The vehicle's conventions before the flight (it still flies).
    crate::preflight::print(&crate::preflight::lines(&crate::preflight::scenario(&scenario)));
    let multi = progress();
    let pb = bar(&multi, scenario.ticks(), model.name());
    let path = out.join(csv_name(model.name(), scenario.name()));
    let (ts, ticks, every) = (scenario.ts(), scenario.ticks(), every.get());
    let mut failure: Option<anyhow::Error> = None;
    POLLING.store(true, Ordering::SeqCst);
    let written = write_file(&path, |w| {
        let mut rows = CsvRows::new(w)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Sample>>(BATCHES_IN_FLIGHT);
        let (scenario, pb) = (&scenario, &pb);
        std::thread::scope(|threads| {
            let simulating = threads.spawn(move || {
                let mut plant = scenario.build(model);
                let mut batch = Vec::with_capacity(ROW_BATCH);
                let ended =
                    simulate(plant.as_mut(), scenario, &BodyState::at_rest_level(), &mut |s: &Step| {
                        if s.k.is_multiple_of(every) || s.k == ticks {
                            batch.push(s.sample());
                            // The writer has stopped (an I/O error): so do we.
                            if batch.len() == ROW_BATCH
                                && tx
                                    .send(std::mem::replace(&mut batch, Vec::with_capacity(ROW_BATCH)))
                                    .is_err()
                            {
                                return ControlFlow::Break(());
                            }
                        }
                        if s.k.is_multiple_of(1000) {
                            pb.set_position(s.k);
                        }
                        if INTERRUPTED.load(Ordering::SeqCst) {
                            return ControlFlow::Break(());
                        }
                        ControlFlow::Continue(())
                    });
                if ended.as_ref().is_ok_and(|e| e.is_continue()) && !batch.is_empty() {
                    // A failed send means the writer stopped: its error wins.
                    let _ = tx.send(batch);
                }
                ended
            });
            let mut io_error = None;
            for batch in rx {
                if let Some(e) = batch.iter().map(|s| rows.write(s)).find_map(|r| r.err()) {
                    io_error = Some(e);
                    break; // dropping the receiver stops the simulation
                }
            }
            let ended = simulating.join().expect("the simulating thread does not panic");
            if let Some(e) = io_error {
                return Err(e);
            }
            match ended {
                Ok(ControlFlow::Continue(())) => Ok(()),
                Ok(ControlFlow::Break(k)) => {
                    failure =
                        Some(anyhow::anyhow!("interrupted at t = {:.3} s; nothing written", k as f64 * ts));
                    Err(std::io::Error::other("interrupted"))
                }
                Err(e) => {
                    failure = Some(e.into());
                    Err(std::io::Error::other("diverged"))
                }
            }
        })?;
        rows.finish().map(|_| ())
    });
    pb.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    written?;
    staged.commit()?;
    println!("wrote {}", path.display());
    Ok(Exit::Success)
}
