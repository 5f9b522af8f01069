//! No allocation inside the per-tick loop of any model: a counting global
//! allocator (this test binary only) counts heap allocations during the
//! ticks of a closed-loop run, after a warm-up, and, where asked, records
//! which crate's code made each one (from a backtrace taken inside the
//! allocator).

use quadcog_harness::BuildPlant;
use std::alloc::{GlobalAlloc, Layout, System};
use std::backtrace::Backtrace;
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;

use quadcog_harness::tick;
use quadcog_multibody::{Assembly, MultibodyOptions};
use quadcog_registry::ModelKind;

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on parallel threads).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// True while call sites are being recorded.
    static RECORDING: Cell<bool> = const { Cell::new(false) };
    /// True inside the recorder itself (its own allocations are not counted).
    static IN_RECORDER: Cell<bool> = const { Cell::new(false) };
    /// The owner of each recorded allocation, in order.
    static OWNERS: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

/// Who asked for the allocation: the innermost frame whose source file is
/// rapier's or parry's (`"rapier"`) or this workspace's (`"quadcog"`).
/// Frames of the standard library, of other dependencies (nalgebra
/// allocates on behalf of its caller) and of this test's allocator are
/// skipped. Files, not symbols, decide: with line tables only, inlined
/// frames carry no crate path, but every frame carries its file.
fn owner(backtrace: &str) -> String {
    for line in backtrace.lines() {
        let Some(file) = line.trim_start().strip_prefix("at ") else { continue };
        if let Some((_, in_registry)) = file.split_once("registry/src/") {
            // `index.crates.io-<hash>/<crate>-<version>/src/...`
            let krate = in_registry.split('/').nth(1).unwrap_or("");
            if krate.starts_with("rapier3d") || krate.starts_with("parry3d") {
                return "rapier".to_owned();
            }
        } else if file.starts_with("/rustc/") || file.contains("tests/allocations.rs") {
            continue;
        } else if file.contains("crates/") || file.starts_with("./src") || file.starts_with("src/") {
            return "quadcog".to_owned();
        }
    }
    "unknown".to_owned()
}

fn count() {
    if IN_RECORDER.with(Cell::get) {
        return;
    }
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
    if RECORDING.with(Cell::get) {
        IN_RECORDER.with(|r| r.set(true));
        let owner = owner(&Backtrace::force_capture().to_string());
        OWNERS.with(|o| o.borrow_mut().push(owner));
        IN_RECORDER.with(|r| r.set(false));
    }
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator; only counts (and, when asked,
// records a backtrace first, with its own allocations excluded by the
// thread-local guard).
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

/// Allocations during `ticks` controller ticks of `model`, after `warm_up`,
/// and (when `record`) how many each crate made.
fn allocations_per_loop(
    model: ModelKind,
    warm_up: u64,
    ticks: u64,
    record: bool,
) -> (usize, BTreeMap<String, usize>) {
    let scenario = quadcog_models::resolve("lateral-payload-0.2kg").unwrap();
    let mut plant = scenario.build(model);
    let mut controller = scenario.new_controller();
    let mut step = |k: u64| {
        tick(plant.as_mut(), &mut controller, &scenario.schedule().at(k), scenario.ts());
    };
    (0..warm_up).for_each(&mut step);
    OWNERS.with(|o| o.borrow_mut().clear());
    let before = allocations();
    RECORDING.with(|r| r.set(record));
    (warm_up..warm_up + ticks).for_each(&mut step);
    RECORDING.with(|r| r.set(false));
    let n = allocations() - before;
    let mut by_owner = BTreeMap::new();
    for owner in OWNERS.with(|o| std::mem::take(&mut *o.borrow_mut())) {
        *by_owner.entry(owner).or_insert(0) += 1;
    }
    (n, by_owner)
}

#[test]
fn equation_model_loop_does_not_allocate() {
    assert_eq!(allocations_per_loop(quadcog_models::EQUATIONS, 10, 5_000, false).0, 0);
}

/// The recorder attributes allocations correctly: one made by this
/// workspace's code (a trajectory's vector) is owned by a `quadcog` crate.
#[test]
fn recorder_attributes_our_own_allocations_to_us() {
    OWNERS.with(|o| o.borrow_mut().clear());
    RECORDING.with(|r| r.set(true));
    let scenario = std::hint::black_box(quadcog_models::resolve("hover-no-payload")).unwrap();
    RECORDING.with(|r| r.set(false));
    let owners = OWNERS.with(|o| std::mem::take(&mut *o.borrow_mut()));
    drop(scenario);
    assert!(!owners.is_empty());
    assert!(owners.iter().all(|o| o == "quadcog"), "{owners:?}");
}

/// Allocations per engine step that rapier 0.36.1 itself makes inside
/// `PhysicsPipeline::step`, found by breaking on the allocator under gdb and
/// read in rapier's source:
/// - compound, 2: `StageSync::new` collects a `Vec` of per-worker cursors on
///   every island solve (`staged_island_solver/init.rs`), and the
///   modified-body list is taken with `mem::take` every step
///   (`physics_pipeline/substep.rs`), so the first mutable access to a body
///   in the next step (applying the rotor loads, which any force update
///   needs) grows a new one;
/// - welded, 8: the same two, plus the multibody solver's dynamic
///   matrices (nalgebra `DMatrix` clones and permutation vectors, 6).
///
/// Neither can be avoided through rapier's public API: every mutable body
/// access is tracked, and the solver's workspaces are rebuilt by rapier.
const RAPIER_ALLOCATIONS_PER_STEP: [(Assembly, usize); 2] = [(Assembly::Compound, 2), (Assembly::Welded, 8)];

/// Every allocation in the rapier models' loops is made by rapier's own
/// code (none by this workspace's loads, sensing or controller), and there
/// are no more per engine step than the sites above account for.
#[test]
fn rapier_model_loops_allocate_only_inside_rapier() {
    for (assembly, per_step) in RAPIER_ALLOCATIONS_PER_STEP {
        let model = quadcog_models::kind_of(assembly);
        let scenario = quadcog_models::resolve("lateral-payload-0.2kg").unwrap();
        let options: MultibodyOptions = scenario
            .settings_as(&quadcog_multibody::Rapier(assembly))
            .expect("the built-in registry holds the rapier assemblies");
        let steps_per_tick = (scenario.ts() / options.max_engine_dt()).round() as usize;
        let ticks = 1_000;
        let (n, _) = allocations_per_loop(model, 100, ticks as u64, false);
        // A few allocations per run of slack for rapier's growth of its
        // internal vectors.
        let bound = per_step * steps_per_tick * ticks + 16;
        assert!(n <= bound, "{model}: {n} allocations in {ticks} ticks, expected at most {bound}");
        // Who made them (a backtrace each: fewer ticks).
        let (n, owners) = allocations_per_loop(model, 100, 20, true);
        assert!(n > 0, "{model}: rapier stopped allocating: tighten RAPIER_ALLOCATIONS_PER_STEP");
        assert_eq!(owners.keys().collect::<Vec<_>>(), ["rapier"], "{model}: {owners:?}");
        assert_eq!(owners.values().sum::<usize>(), n, "{model}: {owners:?}");
    }
}
