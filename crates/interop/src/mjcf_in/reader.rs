//! The file's compiler settings and default classes, and the frames its
//! elements state (`pos`, `quat`, `axisangle`, `euler`, `xyaxes`, `zaxis`,
//! `fromto`) in {B}.

use super::*;

/// The compiler settings that change what a file means.
pub(super) struct Compiler {
    pub(super) degrees: bool,
    pub(super) eulerseq: String,
    /// `auto`, `true` or `false`.
    pub(super) inertiafromgeom: String,
    pub(super) group_range: [i64; 2],
}

pub(super) struct Reader<'a> {
    pub(super) origin: &'a str,
    pub(super) compiler: Compiler,
    pub(super) defaults: Defaults,
}

/// A frame in {B}: where its origin is and how it is turned; `turned` is
/// false while it is exactly {B}'s orientation (no rounding).
#[derive(Debug, Clone, Copy)]
pub(super) struct Frame {
    pub(super) p: Vector3<f64>,
    pub(super) R: Matrix3<f64>,
    pub(super) turned: bool,
}

impl Frame {
    pub(super) const B: Frame = Frame {
        p: Vector3::new(0.0, 0.0, 0.0),
        R: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        turned: false,
    };

    pub(super) fn then(&self, local: &Frame) -> Frame {
        let p = if self.turned { self.p + self.R * local.p } else { self.p + local.p };
        match (self.turned, local.turned) {
            (false, false) => Frame { p, ..Frame::B },
            (false, true) => Frame { p, R: local.R, turned: true },
            (true, false) => Frame { p, R: self.R, turned: true },
            (true, true) => Frame { p, R: self.R * local.R, turned: true },
        }
    }

    /// A tensor about a point, written in this frame, in {B}.
    pub(super) fn tensor_in_B(&self, I: &Matrix3<f64>) -> Matrix3<f64> {
        if self.turned { self.R * I * self.R.transpose() } else { *I }
    }
}

/// At most [`ECHO_CHARS`] characters of an attribute's text, for a
/// message (an MJCF `pos` of two million numbers was echoed whole).
pub(super) fn echo(text: &str) -> std::borrow::Cow<'_, str> {
    quadcog_input::clip(text, ECHO_CHARS)
}

/// Characters of an attribute a message repeats.
pub(super) const ECHO_CHARS: usize = 40;

impl<'a> Reader<'a> {
    pub(super) fn error(&self, element: &str, problem: &str) -> InteropError {
        InteropError::element(self.origin, element, problem)
    }

    /// The numbers of an attribute, at most `most` of them: one more is an
    /// error before it is parsed (an attribute of millions of numbers
    /// costs no more than its text).
    pub(super) fn numbers(
        &self,
        what: &str,
        key: &str,
        text: &str,
        most: usize,
    ) -> Result<Vec<f64>, InteropError> {
        let mut out = Vec::new();
        for (i, t) in text.split_whitespace().enumerate() {
            if i == most {
                return Err(
                    self.error(what, &format!("{key}=\"{}\" has more than {most} numbers", echo(text)))
                );
            }
            let x = t.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                self.error(what, &format!("{key}=\"{}\": '{}' is not a finite number", echo(text), echo(t)))
            })?;
            out.push(x);
        }
        Ok(out)
    }

    pub(super) fn fixed<const N: usize>(
        &self,
        what: &str,
        attrs: &Attributes,
        key: &str,
    ) -> Result<Option<[f64; N]>, InteropError> {
        let Some(text) = attrs.get(key) else { return Ok(None) };
        let v = self.numbers(what, key, text, N)?;
        let n = v.len();
        v.try_into()
            .map(Some)
            .map_err(|_| self.error(what, &format!("{key}=\"{}\" has {n} numbers, expected {N}", echo(text))))
    }

    /// The numbers of `key`, the first `N` given and the rest from `fill`
    /// (MuJoCo's `gainprm`, `biasprm`, `dynprm`, `size`).
    pub(super) fn padded<const N: usize>(
        &self,
        what: &str,
        attrs: &Attributes,
        key: &str,
        fill: [f64; N],
    ) -> Result<[f64; N], InteropError> {
        let Some(text) = attrs.get(key) else { return Ok(fill) };
        let v = self.numbers(what, key, text, N)?;
        let mut out = fill;
        out[..v.len()].copy_from_slice(&v);
        Ok(out)
    }

    pub(super) fn angle(&self, x: f64) -> f64 {
        if self.compiler.degrees { x.to_radians() } else { x }
    }

    /// The frame of an element from `pos` and its orientation attributes.
    pub(super) fn frame(&self, what: &str, attrs: &Attributes) -> Result<Frame, InteropError> {
        let p = self.fixed::<3>(what, attrs, "pos")?.map(Vector3::from).unwrap_or_else(Vector3::zeros);
        let given: Vec<&str> = ["quat", "axisangle", "euler", "xyaxes", "zaxis"]
            .into_iter()
            .filter(|k| attrs.contains_key(*k))
            .collect();
        if given.len() > 1 {
            return Err(self
                .error(what, &format!("has {} orientations ({}): give one", given.len(), given.join(", "))));
        }
        let R: Option<Matrix3<f64>> = match given.first().copied() {
            None => None,
            Some("quat") => {
                let [w, x, y, z] = self.fixed::<4>(what, attrs, "quat")?.expect("given");
                if [w, x, y, z] == [1.0, 0.0, 0.0, 0.0] {
                    None
                } else {
                    // Scaled by its largest component first: the norm of
                    // "1e200 1e200 0 0" is inf, and q / inf a zero turn.
                    let scale = [w, x, y, z].iter().fold(0.0_f64, |m, c| m.max(c.abs()));
                    if scale == 0.0 {
                        return Err(self.error(what, "quat is zero"));
                    }
                    let q = nalgebra::Quaternion::new(w / scale, x / scale, y / scale, z / scale);
                    Some(*UnitQuaternion::from_quaternion(q).to_rotation_matrix().matrix())
                }
            }
            Some("axisangle") => {
                let [x, y, z, angle] = self.fixed::<4>(what, attrs, "axisangle")?.expect("given");
                let axis = unit(&Vector3::new(x, y, z))
                    .ok_or_else(|| self.error(what, "axisangle has a zero axis"))?;
                (angle != 0.0).then(|| *Rotation3::from_axis_angle(&axis, self.angle(angle)).matrix())
            }
            Some("euler") => {
                let angles = self.fixed::<3>(what, attrs, "euler")?.expect("given");
                let seq: Vec<char> = self.compiler.eulerseq.chars().collect();
                let mut R = Matrix3::identity();
                for (axis, a) in seq.iter().zip(angles) {
                    let unit = match axis.to_ascii_lowercase() {
                        'x' => Vector3::x_axis(),
                        'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let turn = *Rotation3::from_axis_angle(&unit, self.angle(a)).matrix();
                    // Lower case: about the turned (moving) axes; upper: the fixed ones.
                    R = if axis.is_ascii_lowercase() { R * turn } else { turn * R };
                }
                (angles != [0.0; 3]).then_some(R)
            }
            Some("xyaxes") => {
                let v = self.fixed::<6>(what, attrs, "xyaxes")?.expect("given");
                let x = Vector3::new(v[0], v[1], v[2]);
                let y = Vector3::new(v[3], v[4], v[5]);
                let x = unit(&x).ok_or_else(|| self.error(what, "xyaxes has a zero x axis"))?.into_inner();
                let y = unit(&y).ok_or_else(|| self.error(what, "xyaxes has a zero y axis"))?.into_inner();
                let y = (y - x * x.dot(&y))
                    .try_normalize(0.0)
                    .ok_or_else(|| self.error(what, "xyaxes: its y axis is parallel to its x axis"))?;
                Some(Matrix3::from_columns(&[x, y, x.cross(&y)]))
            }
            _ => {
                let z = Vector3::from(self.fixed::<3>(what, attrs, "zaxis")?.expect("given"));
                let z = unit(&z).ok_or_else(|| self.error(what, "zaxis is zero"))?;
                Some(z_to(&z))
            }
        };
        Ok(match R {
            None => Frame { p, ..Frame::B },
            Some(R) => Frame { p, R, turned: true },
        })
    }
}

/// `v` as a unit vector, `None` when it is zero; scaled by its largest
/// component before its norm is taken, so that an axis of 1e200s is one
/// (its norm is inf, and `v / inf` a zero vector that passed as a unit).
pub(super) fn unit(v: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    let scale = v.amax();
    (scale > 0.0).then(|| Unit::new_normalize(v / scale))
}

/// The smallest rotation that takes the z axis to the unit vector `z`
/// (MuJoCo's `zaxis` and `fromto`).
pub(super) fn z_to(z: &Vector3<f64>) -> Matrix3<f64> {
    match UnitQuaternion::rotation_between(&Vector3::z(), z) {
        Some(q) => *q.to_rotation_matrix().matrix(),
        // Opposite: half a turn about x.
        None => Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
    }
}

impl Frame {
    /// A direction written in this frame, in {B}.
    pub(super) fn tensor_axis(&self, v: &Vector3<f64>) -> Vector3<f64> {
        if self.turned { self.R * v } else { *v }
    }
}

impl<'a> Reader<'a> {
    /// The file's `<compiler>` settings and `<default>` classes, read as
    /// MuJoCo reads them; a setting quadcog does not carry is said in
    /// `not_carried`.
    pub(super) fn of(
        root: &Element,
        origin: &'a str,
        not_carried: &mut Vec<String>,
    ) -> Result<Self, InteropError> {
        let compiler = compiler(root, origin, not_carried)?;
        let mut reader = Reader { origin, compiler, defaults: Defaults::default() };
        for d in root.children_named("default") {
            let mut defaults = std::mem::take(&mut reader.defaults);
            defaults.read(d, None, &reader)?;
            reader.defaults = defaults;
        }
        Ok(reader)
    }
}

/// The `<compiler>` settings that change what the file means.
fn compiler(root: &Element, origin: &str, not_carried: &mut Vec<String>) -> Result<Compiler, InteropError> {
    let mut compiler = Compiler {
        degrees: true,
        eulerseq: "xyz".into(),
        inertiafromgeom: "auto".into(),
        group_range: [0, 5],
    };
    let probe = Reader {
        origin,
        compiler: Compiler {
            degrees: true,
            eulerseq: String::new(),
            inertiafromgeom: String::new(),
            group_range: [0, 5],
        },
        defaults: Defaults::default(),
    };
    for c in root.children_named("compiler") {
        if let Some(a) = c.get("angle") {
            compiler.degrees = match a {
                "degree" => true,
                "radian" => false,
                other => {
                    return Err(probe.error("<compiler>", &format!("angle=\"{other}\": degree or radian")));
                }
            };
        }
        if let Some(s) = c.get("eulerseq") {
            if s.len() != 3 || !s.chars().all(|ch| "xyzXYZ".contains(ch)) {
                return Err(
                    probe.error("<compiler>", &format!("eulerseq=\"{s}\": three of x, y, z, X, Y, Z"))
                );
            }
            compiler.eulerseq = s.to_owned();
        }
        if let Some(s) = c.get("inertiafromgeom") {
            compiler.inertiafromgeom = s.to_owned();
        }
        if let Some(g) = c.get("inertiagrouprange") {
            let v: Vec<i64> = g.split_whitespace().filter_map(|t| t.parse().ok()).collect();
            compiler.group_range = v
                .try_into()
                .map_err(|_| probe.error("<compiler>", "inertiagrouprange needs two integers"))?;
        }
        // A number MuJoCo reads, or the file is refused as MuJoCo refuses
        // it (settotalmass="abc" was ignored).
        let number = |key: &str| -> Result<Option<f64>, InteropError> {
            c.get(key)
                .map(|m| {
                    m.trim().parse::<f64>().ok().filter(|m| m.is_finite()).ok_or_else(|| {
                        probe.error("<compiler>", &format!("{key}=\"{}\" is not a finite number", echo(m)))
                    })
                })
                .transpose()
        };
        if number("settotalmass")?.is_some_and(|m| m > 0.0) {
            return Err(probe.error(
                "<compiler>",
                "settotalmass rescales every body's mass: write the masses themselves",
            ));
        }
        for key in ["boundmass", "boundinertia"] {
            if number(key)?.is_some_and(|m| m > 0.0) {
                not_carried.push(format!(
                    "<compiler {key}>: MuJoCo raises lighter bodies to it; quadcog keeps the file's numbers"
                ));
            }
        }
        if c.get("balanceinertia") == Some("true") {
            not_carried.push("<compiler balanceinertia>: MuJoCo mends non-physical inertias; quadcog keeps the file's numbers".into());
        }
    }
    Ok(compiler)
}
