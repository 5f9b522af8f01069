use super::*;
use crate::kind::MAX_NAME_LEN;

/// A screen of no particular engine.
const SCREEN: Tolerance = Tolerance { angles: 1e-4, z: 1e-4, xy_relative: 1e-4 };

/// A plant that holds its state: what a build needs and nothing more.
struct Still(quadcog_plant::BodyState, Vehicle);

impl quadcog_plant::Plant for Still {
    fn name(&self) -> &str {
        "still"
    }
    fn set_state(&mut self, state: &quadcog_plant::BodyState) {
        self.0 = *state;
    }
    fn state(&self) -> quadcog_plant::BodyState {
        self.0
    }
    fn advance(&mut self, _: &quadcog_plant::Input, _: f64) {}
}

impl VehiclePlant for Still {
    fn vehicle(&self) -> &Vehicle {
        &self.1
    }
    fn carry(&mut self, vehicle: &Vehicle, state: &quadcog_plant::BodyState) {
        self.1 = vehicle.clone();
        self.0 = *state;
    }
}

/// A model (an engine with a step when `engine`): what a registration
/// needs and nothing more.
struct Extra(&'static str, bool);

impl Model for Extra {
    type Settings = f64;
    fn name(&self) -> &'static str {
        self.0
    }
    fn engine(&self) -> Option<EngineDef<f64>> {
        self.1.then_some(EngineDef {
            order: 2.0,
            screen: SCREEN,
            step: |dt, r| EngineStep { dt: dt / f64::from(r.get()), substeps: 1 },
        })
    }
    fn default_settings(&self) -> f64 {
        1e-4
    }
    fn parse_settings(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<f64, FieldError> {
        section.get("dt").and_then(toml::Value::as_float).ok_or_else(|| cx.invalid("dt", "a number"))
    }
    fn build(&self, vehicle: &Vehicle, _: &f64, _: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        Box::new(Still(quadcog_plant::BodyState::at_rest_level(), vehicle.clone()))
    }
}

fn three() -> (Registry, [ModelKind; 3]) {
    let mut r = Registry::new(Extra("reference", false)).expect("a usable name");
    let a = r.register(Extra("a", true)).expect("a free name");
    let b = r.register(Extra("b", true)).expect("a free name");
    let reference = r.reference();
    (r, [reference, a, b])
}

#[test]
fn a_registry_holds_its_reference_first_and_its_models_in_order() {
    let (r, [reference, a, b]) = three();
    assert_eq!(r.all(), [reference, a, b]);
    assert_eq!(reference, ModelKind::new(0, "reference"));
    assert_eq!(r.engines(), [a, b], "the reference is no engine here");
    assert_eq!(r.parse("b"), Ok(b));
    let err = r.parse("c").unwrap_err();
    assert!(err.contains("reference, a, b"), "{err}");
}

#[test]
fn a_registry_is_a_value_the_others_do_not_see() {
    let (mut mine, _) = three();
    let extra = mine.register(Extra("extra", true)).expect("a free name");
    assert_eq!(extra.index(), 3);
    assert_eq!(mine.engines().last(), Some(&extra));
    assert_eq!(mine.engine(extra).map(|e| e.order), Some(2.0));
    let (other, _) = three();
    assert_eq!(other.named("extra"), None, "another registry does not see it");
    assert_eq!(other.engine(extra), None, "nor answers for its handle");
    // A clone shares the models; registering in it leaves the original.
    let mut copy = mine.clone();
    copy.register(Extra("more", true)).expect("a free name");
    assert_eq!((mine.all().len(), copy.all().len()), (4, 5));
}

#[test]
fn a_taken_or_unusable_name_is_refused() {
    let (mut r, _) = three();
    assert_eq!(r.register(Extra("a", true)), Err(RegistryError::Taken("a".into())));
    for bad in ["", "Euler", "a b", "a/b", "ä"] {
        assert_eq!(r.register(Extra(bad, true)), Err(RegistryError::BadName(bad.into())), "{bad:?}");
        assert!(Registry::new(Extra(bad, false)).is_err(), "{bad:?} as a reference");
    }
    assert_eq!(r.all().len(), 3, "nothing was added");
}

/// A record's model read back is found by the registry that places
/// it: at its place there, in each registry its own; one the registry
/// does not hold is an error naming the registered ones; before it is
/// placed no registry finds it; a name no model can have is refused
/// as it is read.
#[test]
fn a_record_read_back_is_placed_by_the_registry_passed_in() {
    let read = |name: &str| -> Result<ModelKind, serde::de::value::Error> {
        serde::Deserialize::deserialize(serde::de::value::StrDeserializer::new(name))
    };
    let (r, [_, a, b]) = three();
    let mut other = Registry::new(Extra("reference", false)).unwrap();
    let b_there = other.register(Extra("b", true)).unwrap();
    assert_ne!(b, b_there, "b at another place");
    let unplaced = read("b").unwrap();
    assert_eq!((r.engine(unplaced), r.named("b")), (None, Some(b)), "nothing finds it unplaced");
    let (mut here, mut there) = (unplaced, unplaced);
    here.place(&r).unwrap();
    there.place(&other).unwrap();
    assert_eq!((here, there), (b, b_there));
    let mut records = vec![Some(read("a").unwrap()), None, Some(read("b").unwrap())];
    records.place(&r).unwrap();
    assert_eq!(records, [Some(a), None, Some(b)]);
    let err = read("a").unwrap().place(&other).unwrap_err();
    assert!(err.contains("unknown model \"a\"") && err.contains("reference, b"), "{err}");
    let refused = read("Not a name").unwrap_err().to_string();
    assert!(refused.contains("lower-case"), "{refused}");
}

/// A handle holds its name inline: the longest name registers and
/// reads back whole, one byte more is refused (not cut, not leaked).
#[test]
fn a_name_is_at_most_max_name_len_bytes_and_the_handle_holds_it() {
    let (mut r, _) = three();
    let longest: &'static str = "a234567890123456789012345678901z";
    assert_eq!(longest.len(), MAX_NAME_LEN);
    let m = r.register(Extra(longest, true)).unwrap();
    assert_eq!((m.name(), m.to_string(), r.named(longest)), (longest, longest.to_owned(), Some(m)));
    let past: &'static str = "a234567890123456789012345678901zz";
    assert_eq!(r.register(Extra(past, true)), Err(RegistryError::BadName(past.into())));
    let said = RegistryError::BadName(past.into()).to_string();
    assert!(said.contains(&format!("at most {MAX_NAME_LEN}")), "{said}");
    assert!(
        ModelKind::new(1, "b") < ModelKind::new(1, "c") && ModelKind::new(1, "c") < ModelKind::new(2, "a")
    );
}

#[test]
fn a_registry_flying_some_models_keeps_the_others_registered() {
    let (r, [reference, a, b]) = three();
    let only_b = r.flying(&["b"]).expect("known names");
    assert_eq!(only_b.all(), [reference, b], "the reference is always flown");
    assert_eq!(only_b.engines(), [b]);
    assert_eq!(only_b.engine(a).map(|e| e.order), Some(2.0), "a's handle still finds it");
    assert_eq!(only_b.named("a"), Some(a), "and its name");
    assert_eq!(only_b.registered(), ["reference", "a", "b"]);
    let err = r.flying(&["c"]).unwrap_err();
    assert!(err.contains("reference, a, b"), "{err}");
    // A section of a model left out is still read.
    let sections = [("a".to_owned(), toml::toml! { dt = 2e-4 }.into())].into_iter().collect();
    let configured = only_b
        .configure(Path::new("s.toml"), &sections, &|_, _, _| Ok(()), 1e-3)
        .expect("a's section is known");
    assert_eq!(format!("{:?}", configured[a.index()]), "a: 0.0002");
}

/// An engine that cannot fly in a wind, nor a controller period its
/// step does not divide.
struct Windless;

impl Model for Windless {
    type Settings = f64;
    fn name(&self) -> &'static str {
        "windless"
    }
    fn engine(&self) -> Option<EngineDef<f64>> {
        Extra("windless", true).engine()
    }
    fn default_settings(&self) -> f64 {
        1e-3
    }
    fn parse_settings(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<f64, FieldError> {
        Extra("windless", true).parse_settings(section, cx)
    }
    fn refusal(&self, dt: &f64, flight: &Flight<'_>) -> Option<String> {
        if flight.wind {
            return Some("windless cannot fly a wind".to_owned());
        }
        (flight.ts < *dt).then(|| format!("windless steps {dt} s"))
    }
    fn build(&self, vehicle: &Vehicle, s: &f64, r: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        Extra("windless", true).build(vehicle, s, r)
    }
}

#[test]
fn a_model_that_cannot_fly_a_flight_says_so_with_its_settings_and_can_be_left_out() {
    let (mut r, [reference, a, b]) = three();
    let windless = r.register(Windless).unwrap();
    let vehicle =
        Vehicle::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles/paper.toml"))
            .unwrap();
    let flight = Flight { vehicle: &vehicle, ts: 1e-3, wind: false, events: true };
    let sections = [("windless".to_owned(), toml::toml! { dt = 2e-3 }.into())].into_iter().collect();
    let defaults = r.configure(Path::new("s.toml"), &Default::default(), &|_, _, _| Ok(()), 1e-3).unwrap();
    let slow = r.configure(Path::new("s.toml"), &sections, &|_, _, _| Ok(()), 1e-3).unwrap();
    assert!(defaults.iter().all(|c| c.refusal(&flight).is_none()), "no wind, a step that fits");
    assert_eq!(slow[windless.index()].refusal(&flight).as_deref(), Some("windless steps 0.002 s"));
    let windy = Flight { wind: true, ..flight };
    assert_eq!(defaults[windless.index()].refusal(&windy).as_deref(), Some("windless cannot fly a wind"));
    assert!(defaults[a.index()].refusal(&windy).is_none(), "a model flies everything by default");
    let left = r.leaving_out(&[windless, reference]);
    assert_eq!(left.all(), [reference, a, b], "the reference always flies");
    assert_eq!(left.named("windless"), Some(windless), "and a model left out stays registered");
    let other = three().0.leaving_out(&[ModelKind::new(1, "z")]);
    assert_eq!(other.all().len(), 3, "a handle of another registry leaves nothing out");
}

#[test]
fn a_model_built_at_its_defaults_has_its_engine_step() {
    let (mut r, [reference, ..]) = three();
    let extra = r.register(Extra("extra", true)).unwrap();
    let vehicle =
        Vehicle::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles/paper.toml"))
            .unwrap();
    let (_, step) = r.build_default(extra, &vehicle).unwrap();
    assert_eq!(step, Some(EngineStep { dt: 1e-4, substeps: 1 }));
    let (_, step) = r.build_default(reference, &vehicle).unwrap();
    assert_eq!(step, None, "the reference is no engine");
    assert!(three().0.build_default(extra, &vehicle).is_none(), "a handle of another registry");
}
