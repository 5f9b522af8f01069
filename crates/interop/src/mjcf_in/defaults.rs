//! MJCF's default classes: templates a class inherits from its parent.

use super::*;

/// The default classes: each class's parent and its element templates
/// (`geom`, `site`, `joint`, `actuator`: every actuator shortcut writes the
/// one actuator template).
#[derive(Default)]
pub(super) struct Defaults {
    pub(super) parent: BTreeMap<String, Option<String>>,
    pub(super) templates: BTreeMap<(String, String), Attributes>,
}

pub(super) const MAIN: &str = "main";

pub(super) fn template_kind(element: &str) -> Option<&'static str> {
    match element {
        "geom" => Some("geom"),
        "site" => Some("site"),
        "joint" => Some("joint"),
        "general" | "motor" | "position" | "velocity" | "intvelocity" | "damper" | "cylinder" | "muscle"
        | "adhesion" => Some("actuator"),
        _ => None,
    }
}

impl Defaults {
    pub(super) fn read(&mut self, e: &Element, parent: Option<&str>, r: &Reader) -> Result<(), InteropError> {
        let class = match parent {
            None => e.get("class").unwrap_or(MAIN).to_owned(),
            Some(_) => e
                .get("class")
                .ok_or_else(|| r.error("<default>", "a nested <default> needs a class"))?
                .to_owned(),
        };
        if self.parent.insert(class.clone(), parent.map(str::to_owned)).is_some() {
            return Err(r.error(&format!("default class '{class}'"), "is defined twice"));
        }
        for child in &e.children {
            if child.name == "default" {
                self.read(child, Some(&class), r)?;
            } else if let Some(kind) = template_kind(&child.name) {
                let t = self.templates.entry((class.clone(), kind.to_owned())).or_default();
                for (k, v) in &child.attributes {
                    t.insert(k.clone(), v.clone());
                }
            }
        }
        Ok(())
    }

    /// The attributes of `e` (a `kind` element) with its class's defaults
    /// beneath them: the class chain from `main` down, then `e`'s own.
    pub(super) fn resolve(
        &self,
        e: &Element,
        kind: &str,
        class: &str,
        r: &Reader,
    ) -> Result<Attributes, InteropError> {
        let class = e.get("class").unwrap_or(class);
        if !self.parent.contains_key(class) && class != MAIN {
            return Err(
                r.error(&e.label(0), &format!("names the default class '{class}', which is not defined"))
            );
        }
        let mut chain = vec![class.to_owned()];
        while let Some(Some(p)) = self.parent.get(chain.last().expect("non-empty")) {
            chain.push(p.clone());
        }
        let mut out = Attributes::new();
        for c in chain.iter().rev() {
            if let Some(t) = self.templates.get(&(c.clone(), kind.to_owned())) {
                out.extend(t.iter().map(|(k, v)| (k.clone(), v.clone())));
            }
        }
        out.extend(e.attributes.iter().filter(|(k, _)| k != "class").map(|(k, v)| (k.clone(), v.clone())));
        Ok(out)
    }
}
