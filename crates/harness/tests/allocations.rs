//! No allocation inside the per-tick loop of any model: a counting global
//! allocator (this test binary only) counts heap allocations during the
//! ticks of a closed-loop run, after a warm-up.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use quadcog_controller::{Controller, Measurement};
use quadcog_harness::{ModelKind, Scenario};

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on parallel threads).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations during `ticks` controller ticks of `model`, after `warm_up`.
fn allocations_per_loop(model: ModelKind, warm_up: u64, ticks: u64) -> usize {
    let scenario = Scenario::resolve("lateral-payload-0.2kg").unwrap();
    let mut plant = model.build(&scenario, 1);
    let mut controller = Controller::new(scenario.controller).unwrap();
    let mut tick = |k: u64| {
        let out = controller.tick(&scenario.schedule.at(k), &Measurement::from(&plant.state()));
        plant.advance(&out.loads, scenario.ts());
    };
    (0..warm_up).for_each(&mut tick);
    let before = allocations();
    (warm_up..warm_up + ticks).for_each(&mut tick);
    allocations() - before
}

#[test]
fn equation_model_loop_does_not_allocate() {
    assert_eq!(allocations_per_loop(ModelKind::Equations, 10, 5_000), 0);
}

/// Allocations per engine step that rapier 0.36.1 itself makes inside
/// `PhysicsPipeline::step` (aligned solver workspaces, found with
/// callgrind's caller tree: `_mid_memalign` under the substep solve), which
/// this workspace cannot avoid without patching rapier: measured exactly 2
/// (compound) and 10 (welded) per step, plus a handful per run. The bounds
/// guard against our own code adding any: the loads, the sensing and the
/// controller allocate nothing.
const RAPIER_ALLOCATIONS_PER_STEP: [(ModelKind, usize); 2] =
    [(ModelKind::Compound, 2), (ModelKind::Welded, 10)];

#[test]
fn rapier_model_loops_allocate_only_inside_rapier() {
    for (model, per_step) in RAPIER_ALLOCATIONS_PER_STEP {
        let scenario = Scenario::resolve("lateral-payload-0.2kg").unwrap();
        let options = model.engine_options(&scenario, 1).unwrap();
        let steps_per_tick = (scenario.ts() / options.max_engine_dt).round() as usize;
        let ticks = 1_000;
        let n = allocations_per_loop(model, 100, ticks as u64);
        // A few allocations per run of slack for rapier's growth of its
        // internal vectors.
        let bound = per_step * steps_per_tick * ticks + 16;
        assert!(n <= bound, "{model}: {n} allocations in {ticks} ticks, expected at most {bound}");
    }
}
