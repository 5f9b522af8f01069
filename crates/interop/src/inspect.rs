//! The composite mass properties of a vehicle, and whether each part is a
//! physical rigid body (what MuJoCo, Drake and Gazebo require).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use quadcog_vehicle::mass::satisfies_triangle_inequality;
use quadcog_vehicle::{PartRole, Vehicle, principal_moments};
use serde::Serialize;

/// What `quadcog inspect` reports. Keys follow the project's names: G in
/// `p_OG_B` and `I_G_B` is the vehicle's centre of gravity (the CoG C of
/// the code; not the inertial frame {G}), everything in {B}, SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// The vehicle's name.
    pub name: String,
    /// Total mass, kg (a scenario's payload included).
    pub mass: f64,
    /// The CoG from O, in {B}, m.
    pub p_OG_B: [f64; 3],
    /// Inertia about O, in {B}, kg m^2, row-major.
    pub I_O_B: [[f64; 3]; 3],
    /// Inertia about the CoG, in {B}, kg m^2, row-major.
    pub I_G_B: [[f64; 3]; 3],
    /// Principal moments about the CoG, ascending, kg m^2.
    pub principal_moments: [f64; 3],
    /// The principal axes in {B}, one row each, in the order of the
    /// moments, right-handed.
    pub principal_axes_B: [[f64; 3]; 3],
    /// `min_i (I_j + I_k - I_i)` of the composite's principal moments,
    /// kg m^2: negative when the composite breaks the triangle inequality.
    pub triangle_margin: f64,
    /// Whether the composite about its CoG satisfies the triangle
    /// inequality.
    pub composite_physical: bool,
    /// Whether the composite and every part do: what an engine that
    /// checks each body (MuJoCo's compiler) needs to load the file as it
    /// is.
    pub physical: bool,
    /// The rotors in motor order.
    pub rotors: Vec<RotorReport>,
    /// Every part, in the vehicle's order (the payload last).
    pub parts: Vec<PartReport>,
}

/// One rotor of an [`Inspection`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotorReport {
    /// Motor number 1..=4.
    pub index: usize,
    /// The propeller joint J_i from O, in {B}, m.
    pub p_OJ_B: [f64; 3],
    /// Sign of the reaction torque about +z of {B}.
    pub reaction_sign: i8,
}

/// One part of an [`Inspection`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartReport {
    /// Name.
    pub name: String,
    /// structure, motor, propeller or payload.
    pub role: &'static str,
    /// Mass, kg.
    pub mass: f64,
    /// Its centre of mass from O, in {B}, m.
    pub p_OAcm_B: [f64; 3],
    /// Inertia about its centre of mass, in {B}, kg m^2, row-major.
    pub I_Acm_B: [[f64; 3]; 3],
    /// Principal moments about its centre, kg m^2.
    pub principal_moments: [f64; 3],
    /// Where the inertia comes from: "shape" or "explicit".
    pub inertia_from: &'static str,
    /// Whether its principal moments satisfy the triangle inequality.
    pub physical: bool,
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)]))
}

/// The principal moments (ascending) and axes (as rows, right-handed) of a
/// symmetric tensor.
fn principal_axes(I: &Matrix3<f64>) -> ([f64; 3], [[f64; 3]; 3]) {
    let eigen = SymmetricEigen::new(*I);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let moments = order.map(|i| eigen.eigenvalues[i]);
    let mut axes: [Vector3<f64>; 3] = order.map(|i| eigen.eigenvectors.column(i).into_owned());
    if axes[0].cross(&axes[1]).dot(&axes[2]) < 0.0 {
        axes[2] = -axes[2];
    }
    (moments, axes.map(|a| [a.x, a.y, a.z]))
}

/// The mass properties and physicality of `vehicle` (with its payload,
/// if it carries one).
pub fn inspect(vehicle: &Vehicle) -> Inspection {
    let mp = vehicle.mass_properties();
    let (principal, axes) = principal_axes(&mp.I_C_B);
    let triangle_margin = (0..3)
        .map(|i| principal[(i + 1) % 3] + principal[(i + 2) % 3] - principal[i])
        .fold(f64::INFINITY, f64::min);
    let composite_physical = satisfies_triangle_inequality(&principal);
    let parts: Vec<PartReport> = vehicle
        .parts()
        .iter()
        .map(|p| {
            let moments = principal_moments(&p.I_Acm_B);
            PartReport {
                name: p.name.clone(),
                role: match p.role {
                    PartRole::Structure => "structure",
                    PartRole::Motor(_) => "motor",
                    PartRole::Propeller(_) => "propeller",
                    PartRole::Payload => "payload",
                },
                mass: p.mass,
                p_OAcm_B: p.p_OAcm_B.into(),
                I_Acm_B: rows(&p.I_Acm_B),
                principal_moments: moments,
                inertia_from: if p.explicit_inertia { "explicit" } else { "shape" },
                physical: satisfies_triangle_inequality(&moments),
            }
        })
        .collect();
    Inspection {
        name: vehicle.name().to_owned(),
        mass: mp.mass,
        p_OG_B: mp.p_OC_B.into(),
        I_O_B: rows(&mp.I_O_B),
        I_G_B: rows(&mp.I_C_B),
        principal_moments: principal,
        principal_axes_B: axes,
        triangle_margin,
        composite_physical,
        physical: composite_physical && parts.iter().all(|p| p.physical),
        rotors: vehicle
            .rotors()
            .iter()
            .map(|r| RotorReport {
                index: r.index,
                p_OJ_B: r.p_OJ_B.into(),
                reaction_sign: if r.reaction_sign > 0.0 { 1 } else { -1 },
            })
            .collect(),
        parts,
    }
}

impl std::fmt::Display for Inspection {
    /// The report as text: the composite, the rotors, a table of the parts.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v3 = |v: &[f64; 3]| format!("({:.6}, {:.6}, {:.6})", v[0], v[1], v[2]);
        let m3 = |m: &[[f64; 3]; 3], f: &mut std::fmt::Formatter<'_>| -> std::fmt::Result {
            for row in m {
                writeln!(f, "    [{:>13.6e} {:>13.6e} {:>13.6e}]", row[0], row[1], row[2])?;
            }
            Ok(())
        };
        writeln!(f, "vehicle {}", self.name)?;
        writeln!(f, "  mass            {:.6} kg", self.mass)?;
        writeln!(f, "  CoG from O      {} m (in {{B}})", v3(&self.p_OG_B))?;
        writeln!(f, "  inertia about O, kg m^2 (in {{B}}):")?;
        m3(&self.I_O_B, f)?;
        writeln!(f, "  inertia about the CoG, kg m^2 (in {{B}}):")?;
        m3(&self.I_G_B, f)?;
        writeln!(f, "  principal moments about the CoG, kg m^2, and their axes in {{B}}:")?;
        for (moment, axis) in self.principal_moments.iter().zip(&self.principal_axes_B) {
            writeln!(f, "    {moment:>13.6e} along {}", v3(axis))?;
        }
        let verdict = |ok: bool| if ok { "satisfies" } else { "BREAKS" };
        writeln!(
            f,
            "  composite {} the triangle inequality (min I_j + I_k - I_i = {:.4e} kg m^2)",
            verdict(self.composite_physical),
            self.triangle_margin
        )?;
        let broken: Vec<&str> = self.parts.iter().filter(|p| !p.physical).map(|p| p.name.as_str()).collect();
        if broken.is_empty() {
            writeln!(f, "  every part is a physical rigid body")?;
        } else {
            writeln!(
                f,
                "  not a physical rigid body: {} (engines that check each body refuse it; docs/interop.md)",
                broken.join(", ")
            )?;
        }
        writeln!(f, "rotors (J_i from O in {{B}}, m; reaction torque sign about +z):")?;
        for r in &self.rotors {
            writeln!(f, "  {}  {}  {:+}", r.index, v3(&r.p_OJ_B), r.reaction_sign)?;
        }
        writeln!(f, "parts:")?;
        writeln!(
            f,
            "  {:<14} {:<9} {:>9} {:>28} {:>40} {:<8} physical",
            "name", "role", "mass kg", "centre from O, m", "principal moments, kg m^2", "inertia"
        )?;
        for p in &self.parts {
            let m = &p.principal_moments;
            writeln!(
                f,
                "  {:<14} {:<9} {:>9.5} {:>28} {:>40} {:<8} {}",
                p.name,
                p.role,
                p.mass,
                format!("({:.4}, {:.4}, {:.4})", p.p_OAcm_B[0], p.p_OAcm_B[1], p.p_OAcm_B[2]),
                format!("({:.4e}, {:.4e}, {:.4e})", m[0], m[1], m[2]),
                p.inertia_from,
                if p.physical { "yes" } else { "NO" }
            )?;
        }
        Ok(())
    }
}
