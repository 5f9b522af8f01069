//! quadcog's own `<custom>` entries (`quadcog export` writes them):
//! acknowledged non-physical inertias and `[aero]`.

use super::*;

/// The `quadcog:` entries of a file's `<custom>` sections.
pub(super) struct Custom {
    /// Each part's acknowledged non-physical inertia: the reason.
    pub(super) acknowledged: BTreeMap<String, String>,
    /// `quadcog:aero:<field>`'s numbers.
    aero_numbers: BTreeMap<String, Vec<f64>>,
}

impl Custom {
    /// The entries of `root`'s `<custom>` sections.
    pub(super) fn read(root: &Element, r: &Reader) -> Result<Self, InteropError> {
        let mut acknowledged: BTreeMap<String, String> = BTreeMap::new();
        let mut aero_numbers: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        for custom in root.children_named("custom") {
            for c in &custom.children {
                let Some(name) = c.get("name").and_then(|n| n.strip_prefix(QUADCOG_CUSTOM_PREFIX)) else {
                    continue;
                };
                if let (Some(part), "text") = (name.strip_prefix("non_physical_inertia:"), c.name.as_str()) {
                    acknowledged.insert(part.to_owned(), c.get("data").unwrap_or_default().to_owned());
                } else if let (Some(field), "numeric") = (name.strip_prefix("aero:"), c.name.as_str()) {
                    let data = c.get("data").unwrap_or_default();
                    aero_numbers.insert(
                        field.to_owned(),
                        r.numbers(
                            &format!("numeric '{}'", echo(c.get("name").unwrap_or_default())),
                            "data",
                            data,
                            3,
                        )?,
                    );
                }
            }
        }
        Ok(Custom { acknowledged, aero_numbers })
    }

    /// `[aero]`, when the file has quadcog's aero entries.
    pub(super) fn aero(&self, r: &Reader) -> Result<Option<AeroSpec>, InteropError> {
        let aero_numbers = &self.aero_numbers;
        Ok(if aero_numbers.is_empty() {
            None
        } else {
            let one = |k: &str, default: f64| -> Result<f64, InteropError> {
                match aero_numbers.get(k).map(Vec::as_slice) {
                    None => Ok(default),
                    Some([x]) => Ok(*x),
                    Some(v) => Err(r.error(
                        &format!("numeric 'quadcog:aero:{k}'"),
                        &format!("has {} numbers, expected 1", v.len()),
                    )),
                }
            };
            let three = |k: &str| -> Result<[f64; 3], InteropError> {
                match aero_numbers.get(k) {
                    None => Ok([0.0; 3]),
                    Some(v) => v.clone().try_into().map_err(|v: Vec<f64>| {
                        r.error(
                            &format!("numeric 'quadcog:aero:{k}'"),
                            &format!("has {} numbers, expected 3", v.len()),
                        )
                    }),
                }
            };
            Some(AeroSpec {
                rotor_drag: one("rotor_drag", 0.0)?,
                drag_area: three("drag_area")?,
                centre_of_pressure: three("centre_of_pressure")?,
                air_density: one("air_density", SEA_LEVEL_AIR_DENSITY)?,
            })
        })
    }
}
