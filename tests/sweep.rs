//! The stability envelope of `quadcog sweep` is the same in rapier: cells on
//! both sides of the boundary found by the equation model are re-run through
//! the compound assembly and must get the same classification.

use nalgebra::Vector3;
use quadcog_control_studies::sweep::{Class, GridAxis, SweepGrid, run_cell, run_sweep};

#[test]
fn boundary_cells_classify_the_same_in_rapier() {
    let base = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    // A slice through the edge of the envelope of the default sweep
    // (`quadcog sweep`: heavy payloads far forward diverge).
    let grid = SweepGrid {
        mass: GridAxis { start: 0.2, end: 0.6, count: 9 },
        x: GridAxis { start: 0.04, end: 0.1, count: 4 },
        y: GridAxis::fixed(0.0),
        z: GridAxis::fixed(-0.15),
    };
    let cells = run_sweep(&base, &grid, quadcog_models::EQUATIONS, &|_, _| {});
    let key = |m: f64, x: f64| cells.iter().find(|c| c.mass == m && c.position.x == x).unwrap();
    // Neighbours along the mass axis with different classes.
    let (masses, xs) = (grid.mass.values(), grid.x.values());
    let mut boundary = Vec::new();
    for &x in &xs {
        for w in masses.windows(2) {
            let (a, b) = (key(w[0], x), key(w[1], x));
            if a.class != b.class {
                boundary.push(*a);
                boundary.push(*b);
            }
        }
    }
    assert!(boundary.len() >= 4, "the slice should cross the envelope's edge: {boundary:?}");
    assert!(
        boundary.iter().any(|c| c.class == Class::Diverged)
            && boundary.iter().any(|c| c.class != Class::Diverged)
    );
    // Three boundary pairs (six cells) and one cell deep inside.
    let mut chosen: Vec<_> = boundary.iter().take(6).copied().collect();
    chosen.push(run_cell(&base, quadcog_models::EQUATIONS, 0.1, Vector3::new(0.02, 0.0, -0.15)));
    for cell in chosen {
        let engine = run_cell(&base, quadcog_models::COMPOUND, cell.mass, cell.position);
        assert_eq!(
            engine.class, cell.class,
            "payload {} kg at {:?}: equations {:?} (diverged at {:?}), compound {:?} (diverged at {:?})",
            cell.mass, cell.position, cell.class, cell.diverged_at, engine.class, engine.diverged_at
        );
    }
}
