use super::*;

impl Vehicle {
    /// The paper vehicle (`fixtures/vehicles/paper.toml`, compiled in).
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_VEHICLE_TOML, "fixtures/vehicles/paper.toml")
            .expect("the shipped paper vehicle is valid (checked by a test)")
    }

    /// Validates a parsed description.
    pub fn from_spec(spec: &VehicleSpec, origin: &Path) -> Result<Self, VehicleError> {
        Ok(Self::validate(spec, origin)?)
    }

    pub(super) fn validate(spec: &VehicleSpec, origin: &Path) -> Result<Self, FieldError> {
        let v = Validator(Fields::file(origin));
        v.0.not_blank("name", &spec.name)?;
        let (parts, rotors, rotor_parts) = Self::parts_and_rotors(&v, spec)?;
        let fields: Vec<String> = parts.iter().map(|(_, field)| format!("{field}.position")).collect();
        let parts = parts.into_iter().map(|(part, _)| part).collect();
        let actuator = v.actuator("actuator", &spec.actuator)?;
        let motor_time_constant = Self::valid_motor_time_constant(&v, spec)?;
        let aero = match &spec.aero {
            None => None,
            Some(a) => v.aero(a, &spec.implausible)?,
        };
        let vehicle = Self {
            name: spec.name.clone(),
            origin: origin.to_owned(),
            spec: spec.clone(),
            parts,
            rotors,
            rotor_parts,
            actuator,
            motor_time_constant,
            aero,
        };
        vehicle.plausible_arm(&v)?;
        Self::implausible_keys_name_fields(&v, spec, &fields)?;
        vehicle.parts_within_reach(&v, &fields)?;
        vehicle.physical(&v)?;
        Ok(vehicle)
    }

    /// Every part (each with the field path it was read from: the
    /// structure's, then each rotor's motor and propeller) and the four
    /// rotors by index, each part's name once.
    #[allow(clippy::type_complexity)]
    fn parts_and_rotors(
        v: &Validator,
        spec: &VehicleSpec,
    ) -> Result<(Vec<(Part, String)>, [Rotor; ROTOR_COUNT], [RotorParts; ROTOR_COUNT]), FieldError> {
        // Each part with the field path it was read from.
        let mut parts: Vec<(Part, String)> = Vec::new();
        if spec.parts.is_empty() {
            return Err(v.0.invalid(
                "part",
                "a vehicle needs at least one structural part: the first is the centre the others hang from",
            ));
        }
        for (i, part) in spec.parts.iter().enumerate() {
            let field = format!("part[{i}]");
            parts.push((v.part(&field, part, PartRole::Structure)?, field));
        }
        if spec.rotors.len() != ROTOR_COUNT {
            return Err(v.0.invalid(
                "rotor",
                format!("expected {ROTOR_COUNT} rotors (indices 1..=4), found {}", spec.rotors.len()),
            ));
        }
        let mut rotors: [Option<Rotor>; ROTOR_COUNT] = [None; ROTOR_COUNT];
        let mut rotor_parts = [RotorParts::default(); ROTOR_COUNT];
        for (i, rotor) in spec.rotors.iter().enumerate() {
            let field = format!("rotor[{i}]");
            let r = v.rotor(&field, rotor)?;
            let slot = &mut rotors[r.index - 1];
            if slot.is_some() {
                return Err(v
                    .0
                    .invalid(&format!("{field}.index"), format!("duplicate motor index {}", r.index)));
            }
            *slot = Some(r);
            let own = &mut rotor_parts[r.index - 1];
            for (which, part, role, index) in [
                ("motor", &rotor.motor, PartRole::Motor(r.index), &mut own.motor),
                ("propeller", &rotor.propeller, PartRole::Propeller(r.index), &mut own.propeller),
            ] {
                if let Some(part) = part {
                    let field = format!("{field}.{which}");
                    *index = Some(parts.len());
                    parts.push((v.part(&field, part, role)?, field));
                }
            }
        }
        // Four rotors with no duplicate among indices 1..=4 cover every index.
        let rotors = rotors.map(|r| r.expect("every index 1..=4 present"));
        for (i, (part, field)) in parts.iter().enumerate() {
            if parts[..i].iter().any(|(p, _)| p.name == part.name) {
                return Err(v
                    .0
                    .invalid(&format!("{field}.name"), format!("duplicate part name {:?}", part.name)));
            }
        }
        Ok((parts, rotors, rotor_parts))
    }

    /// `[motor]`'s time constant: none, or a plausible one (or one the file
    /// acknowledges).
    fn valid_motor_time_constant(v: &Validator, spec: &VehicleSpec) -> Result<Option<f64>, FieldError> {
        Ok(match &spec.motor {
            None => None,
            Some(m) => {
                let field = Number::MotorTimeConstant.field();
                let tau = v.0.non_negative(field, m.time_constant)?;
                let (lo, hi) = PLAUSIBLE_MOTOR_TIME_CONSTANT;
                if tau != 0.0 && !(lo..hi).contains(&tau) && !spec.implausible.contains_key(field) {
                    return Err(v.0.invalid(
                        field,
                        format!(
                            "{} s is outside {lo} to {hi} s; if that is meant, say why in the file: \
                             [implausible] \"{field}\" = \"...\"",
                            quadcog_input::short(tau)
                        ),
                    ));
                }
                (tau > 0.0).then_some(tau)
            }
        })
    }

    /// The arm length is not zero, and plausible or the file says why.
    fn plausible_arm(&self, v: &Validator) -> Result<(), FieldError> {
        let spec = &self.spec;
        // Joints are finite, so the mean distance is a number.
        if self.arm_length() <= 0.0 {
            return Err(v.0.invalid(
                "rotor",
                "every propeller joint is on the z axis: the mixer's arm length would be zero",
            ));
        }
        let arm = self.arm_length();
        let (lo, hi) = PLAUSIBLE_ARM_LENGTH;
        if !(lo..=hi).contains(&arm) && !spec.implausible.contains_key(ARM_LENGTH_FIELD) {
            return Err(v.0.invalid(
                ARM_LENGTH_FIELD,
                format!(
                    "the arm length (the joints' mean distance from the z axis) is {} m, outside {lo} to {hi} m; \
                     if that is meant, say why in the file: [implausible] \"{ARM_LENGTH_FIELD}\" = \"...\"",
                    quadcog_input::short(arm)
                ),
            ));
        }
        Ok(())
    }

    /// Every part's (and the centre of pressure's) distance from O is
    /// plausible, or the file says why.
    fn parts_within_reach(&self, v: &Validator, fields: &[String]) -> Result<(), FieldError> {
        let spec = &self.spec;
        let reach = self.plausible_reach();
        let centre_of_pressure =
            self.aero.map(|a| (a.p_OCp_B, Number::CentreOfPressure(0).field().to_owned()));
        for (position, field) in
            self.parts.iter().map(|p| p.p_OAcm_B).zip(fields.iter().cloned()).chain(centre_of_pressure)
        {
            let field = &field;
            let distance = position.norm();
            if distance > reach && !spec.implausible.contains_key(field) {
                return Err(v.0.invalid(
                    field,
                    format!(
                        "{} m from O is more than {PLAUSIBLE_REACH_ARM_LENGTHS} arm lengths ({} m); \
                         if that is meant, say why in the file: [implausible] \"{field}\" = \"...\"",
                        quadcog_input::short(distance),
                        quadcog_input::short(reach)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Each `[implausible]` key names a bounded field, with a reason.
    fn implausible_keys_name_fields(
        v: &Validator,
        spec: &VehicleSpec,
        fields: &[String],
    ) -> Result<(), FieldError> {
        for (field, reason) in &spec.implausible {
            if !fields.contains(field)
                && !BOUNDED_SECTION_FIELDS.contains(&field.as_str())
                && field != ARM_LENGTH_FIELD
                && field != THRUST_TO_WEIGHT_FIELD
            {
                return Err(v.0.invalid(
                    &format!("implausible.{field}"),
                    format!(
                        "names no bounded field (a part position, {ARM_LENGTH_FIELD}, {THRUST_TO_WEIGHT_FIELD}, {})",
                        BOUNDED_SECTION_FIELDS.join(", ")
                    ),
                ));
            }
            v.0.not_blank(&format!("implausible.{field}"), reason)?;
        }
        Ok(())
    }

    /// The composite inertia about the CoG is positive definite and the
    /// rotors' full thrust a plausible multiple of the weight.
    fn physical(&self, v: &Validator) -> Result<(), FieldError> {
        let spec = &self.spec;
        let eigen = SymmetricEigen::new(self.mass_properties().I_C_B).eigenvalues;
        if eigen.iter().any(|&e| e.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)) {
            return Err(v.0.invalid(
                "part",
                format!(
                    "composite inertia about the CoG is not positive definite (eigenvalues {})",
                    eigen.iter().map(|e| quadcog_input::short(*e)).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        // Each rotor's full thrust and the weight, compared as a ratio of
        // finite numbers (a v_max of 1e308 V makes an infinite thrust,
        // which is past the bound as any number is).
        let a = &self.actuator;
        let weight = self.mass_properties().mass * quadcog_plant::STANDARD_GRAVITY;
        let ratio = crate::ROTOR_COUNT as f64 * (a.a * a.v_max + a.b) / weight;
        if ratio > PLAUSIBLE_THRUST_TO_WEIGHT && !spec.implausible.contains_key(THRUST_TO_WEIGHT_FIELD) {
            return Err(v.0.invalid(
                THRUST_TO_WEIGHT_FIELD,
                format!(
                    "the rotors' full thrust (4 (a v_max + b)) is {} times the vehicle's weight, more than \
                     {PLAUSIBLE_THRUST_TO_WEIGHT}; if that is meant, say why in the file: [implausible] \
                     \"{THRUST_TO_WEIGHT_FIELD}\" = \"...\"",
                    quadcog_input::short(ratio)
                ),
            ));
        }
        Ok(())
    }
}

/// The vehicle's own checks (shapes, parts, rotors, actuator), on top of
/// the shared field checks.
pub(super) struct Validator<'a>(pub(super) Fields<'a>);

impl Validator<'_> {
    pub(super) fn finite3(&self, field: &str, x: &[f64; 3]) -> Result<Vector3<f64>, FieldError> {
        self.0.finite3(field, x).map(Vector3::from)
    }

    pub(super) fn shape(&self, field: &str, shape: &ShapeSpec) -> Result<(), FieldError> {
        match *shape {
            ShapeSpec::Cylinder { radius, height, .. } => {
                self.0.positive(&format!("{field}.radius"), radius)?;
                self.0.positive(&format!("{field}.height"), height)?;
            }
            ShapeSpec::SquareTube { length, side, wall, .. } => {
                self.0.positive(&format!("{field}.length"), length)?;
                self.0.positive(&format!("{field}.side"), side)?;
                self.0.positive(&format!("{field}.wall"), wall)?;
                if wall > side / 2.0 {
                    return Err(self.0.invalid(
                        &format!("{field}.wall"),
                        format!(
                            "wall {} m is thicker than half the side {} m",
                            quadcog_input::short(wall),
                            quadcog_input::short(side)
                        ),
                    ));
                }
            }
            ShapeSpec::Brick { size } => {
                for (i, &s) in size.iter().enumerate() {
                    self.0.positive(&format!("{field}.size[{i}]"), s)?;
                }
            }
            ShapeSpec::Point => {}
        }
        Ok(())
    }

    pub(super) fn part(&self, field: &str, spec: &PartSpec, role: PartRole) -> Result<Part, FieldError> {
        self.0.not_blank(&format!("{field}.name"), &spec.name)?;
        let mass = self.0.positive(&format!("{field}.mass"), spec.mass)?;
        let p_OAcm_B = self.finite3(&format!("{field}.position"), &spec.position)?;
        if let Some(shape) = &spec.shape {
            self.shape(&format!("{field}.shape"), shape)?;
        }
        let R_BA = self.orientation(field, spec)?;
        let (I_Acm_A, inertia_field) = self.inertia(field, spec, mass)?;
        self.physical_inertia(field, spec, &I_Acm_A, inertia_field)?;
        // R I R^T rounds its two halves differently; an inertia tensor is
        // symmetric, so the lower triangle mirrors the upper (what every
        // export writes, so that a file reads back bit for bit).
        let I_Acm_B = if spec.orientation.is_some() {
            let turned = R_BA * I_Acm_A * R_BA.transpose();
            Matrix3::from_fn(|i, j| turned[(i.min(j), i.max(j))])
        } else {
            I_Acm_A
        };
        Ok(Part {
            name: spec.name.clone(),
            role,
            mass,
            p_OAcm_B,
            shape: spec.shape.clone(),
            R_BA,
            I_Acm_B,
            explicit_inertia: spec.inertia.is_some() || spec.inertia_tensor.is_some(),
        })
    }

    /// The part's orientation in {B} (roll, pitch, yaw within a turn).
    fn orientation(&self, field: &str, spec: &PartSpec) -> Result<Matrix3<f64>, FieldError> {
        Ok(match spec.orientation {
            Some(rpy) => {
                let rpy = self.finite3(&format!("{field}.orientation"), &rpy)?;
                // Any rotation has angles within a turn; past it, 1e300
                // rad is a rotation no one chose (its sine is noise).
                if let Some(i) = rpy.iter().position(|a| a.abs() > std::f64::consts::TAU) {
                    return Err(self.0.invalid(
                        &format!("{field}.orientation[{i}]"),
                        format!(
                            "{} rad is more than a turn (roll, pitch, yaw in radians, within 2 pi)",
                            quadcog_input::short(rpy[i])
                        ),
                    ));
                }
                rotation_rpy(&rpy)
            }
            None => Matrix3::identity(),
        })
    }

    /// The part's inertia about its centre of mass in its own frame, and
    /// the field it came from: principal moments, a tensor, or its shape's.
    fn inertia(
        &self,
        field: &str,
        spec: &PartSpec,
        mass: f64,
    ) -> Result<(Matrix3<f64>, &'static str), FieldError> {
        Ok(match (spec.inertia, spec.inertia_tensor, &spec.shape) {
            (Some(_), Some(_), _) => {
                return Err(self.0.invalid(
                    &format!("{field}.inertia_tensor"),
                    "give either inertia (principal moments) or inertia_tensor, not both",
                ));
            }
            (Some(inertia), None, _) => {
                for (i, &x) in inertia.iter().enumerate() {
                    let f = format!("{field}.inertia[{i}]");
                    self.0.finite(&f, x)?;
                    if x < 0.0 {
                        return Err(self
                            .0
                            .invalid(&f, format!("must not be negative, got {}", quadcog_input::short(x))));
                    }
                }
                (Matrix3::from_diagonal(&Vector3::from(inertia)), "inertia")
            }
            (None, Some(tensor), _) => {
                for (key, x) in InertiaTensorSpec::KEYS.iter().zip(tensor.entries()) {
                    self.0.finite(&format!("{field}.inertia_tensor.{key}"), x)?;
                }
                (tensor.matrix(), "inertia_tensor")
            }
            (None, None, Some(shape)) => {
                (Matrix3::from_diagonal(&Vector3::from(shape_principal_inertia(shape, mass))), "inertia")
            }
            (None, None, None) => {
                return Err(self.0.invalid(
                    &format!("{field}.shape"),
                    "a part needs a shape, or an explicit inertia or inertia_tensor",
                ));
            }
        })
    }

    /// The inertia is positive semi-definite, and physical unless the file
    /// says why not (and only then).
    fn physical_inertia(
        &self,
        field: &str,
        spec: &PartSpec,
        I_Acm_A: &Matrix3<f64>,
        inertia_field: &str,
    ) -> Result<(), FieldError> {
        let principal = principal_moments(I_Acm_A);
        // Rounding slack of an eigen-solver: a few ulps of the trace.
        let slack = 8.0 * f64::EPSILON * I_Acm_A.trace().abs();
        if let Some(&lowest) = principal.iter().find(|&&e| e < -slack) {
            return Err(self.0.invalid(
                &format!("{field}.{inertia_field}"),
                format!(
                    "is not positive semi-definite (principal moments {}, lowest {}): no mass distribution has a \
                     negative moment",
                    principal.iter().map(|m| quadcog_input::short(*m)).collect::<Vec<_>>().join(", "),
                    quadcog_input::short(lowest)
                ),
            ));
        }
        let physical = satisfies_triangle_inequality(&principal);
        match (&spec.non_physical_inertia, physical) {
            (None, false) => {
                return Err(self.0.invalid(
                    &format!("{field}.{inertia_field}"),
                    format!(
                        "principal inertia {principal:?} breaks the triangle inequality (no mass distribution has it); \
                         set non_physical_inertia = \"<reason>\" to keep it anyway"
                    ),
                ));
            }
            (Some(reason), _) if reason.trim().is_empty() => {
                return Err(self
                    .0
                    .invalid(&format!("{field}.non_physical_inertia"), "the reason must not be empty"));
            }
            (Some(_), true) => {
                return Err(self.0.invalid(
                    &format!("{field}.non_physical_inertia"),
                    "acknowledged, but the inertia satisfies the triangle inequality: remove the acknowledgement",
                ));
            }
            _ => {}
        }
        Ok(())
    }

    pub(super) fn rotor(&self, field: &str, spec: &RotorSpec) -> Result<Rotor, FieldError> {
        let index = spec.index as usize;
        if !(1..=ROTOR_COUNT).contains(&index) {
            return Err(self
                .0
                .invalid(&format!("{field}.index"), format!("must be 1..=4, got {}", spec.index)));
        }
        let p_OJ_B = self.finite3(&format!("{field}.joint"), &spec.joint)?;
        if spec.reaction_sign != 1.0 && spec.reaction_sign != -1.0 {
            return Err(self.0.invalid(
                &format!("{field}.reaction_sign"),
                format!("must be -1 or +1, got {}", quadcog_input::short(spec.reaction_sign)),
            ));
        }
        Ok(Rotor { index, p_OJ_B, reaction_sign: spec.reaction_sign })
    }

    /// The `[aero]` section: `None` when every drag is zero (the effect
    /// skipped entirely). The centre of pressure's reach is checked with
    /// the part positions.
    pub(super) fn aero(
        &self,
        spec: &AeroSpec,
        implausible: &std::collections::BTreeMap<String, String>,
    ) -> Result<Option<Aero>, FieldError> {
        let rotor_drag = self.0.non_negative(Number::RotorDrag.field(), spec.rotor_drag)?;
        for (i, &x) in spec.drag_area.iter().enumerate() {
            self.0.non_negative(&format!("{}[{i}]", Number::DragArea(i).field()), x)?;
        }
        let p_OCp_B = self.finite3(Number::CentreOfPressure(0).field(), &spec.centre_of_pressure)?;
        let field = Number::AirDensity.field();
        let rho = self.0.positive(field, spec.air_density)?;
        let (lo, hi) = PLAUSIBLE_AIR_DENSITY;
        if !(lo..=hi).contains(&rho) && !implausible.contains_key(field) {
            return Err(self.0.invalid(
                field,
                format!(
                    "{rho} kg/m^3 is outside {lo} to {hi} kg/m^3; if that is meant, say why in the file: \
                     [implausible] \"{field}\" = \"...\""
                ),
            ));
        }
        let aero = Aero { rotor_drag, drag_area: Vector3::from(spec.drag_area), p_OCp_B, air_density: rho };
        Ok((aero.has_rotor_drag() || aero.has_body_drag()).then_some(aero))
    }

    pub(super) fn actuator(&self, field: &str, spec: &Actuator) -> Result<Actuator, FieldError> {
        let a = self.0.positive(&format!("{field}.a"), spec.a)?;
        let b = self.0.finite(&format!("{field}.b"), spec.b)?;
        // The reaction torque grows with the voltage (the propellers'
        // aerodynamic torque about their axes, not the in-plane rotor drag
        // of `[aero]`); the yaw mixer divides by c.
        let c = self.0.positive(&format!("{field}.c"), spec.c)?;
        let d = self.0.finite(&format!("{field}.d"), spec.d)?;
        let v_min = self.0.finite(&format!("{field}.v_min"), spec.v_min)?;
        let v_max = self.0.finite(&format!("{field}.v_max"), spec.v_max)?;
        if v_max <= v_min {
            return Err(self.0.invalid(
                &format!("{field}.v_max"),
                format!(
                    "must exceed v_min = {}, got {}",
                    quadcog_input::short(v_min),
                    quadcog_input::short(v_max)
                ),
            ));
        }
        Ok(Actuator { a, b, c, d, v_min, v_max })
    }
}
