//! Scene input never panics: arbitrary text, and law sections of every
//! kind with arbitrary keys and values of any type (NaN, infinities,
//! negative and huge numbers, strings, arrays), are accepted or refused
//! with an error by the law registry and the compression spec's reader.

use proptest::prelude::*;
use snow_lab::laws::{LawBundle, LawRegistry, Slot};
use snow_lab::rig::compression::CompressionSpec;

/// A TOML value of any type.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(-1.0),
            Just(1e300),
            Just(-1e-300),
            any::<f64>(),
        ]
        .prop_map(|v| if v.is_nan() {
            "nan".into()
        } else if v.is_infinite() {
            if v > 0.0 {
                "inf".into()
            } else {
                "-inf".into()
            }
        } else {
            format!("{v:e}")
        }),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z_]{0,12}".prop_map(|s| format!("\"{s}\"")),
        any::<bool>().prop_map(|b| b.to_string()),
        prop::collection::vec(-1e3f64..1e3, 0..4).prop_map(|v| format!(
            "[{}]",
            v.iter()
                .map(|x| format!("[{x:e}, {x:e}]"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    ]
}

/// Keys the laws read, and some they do not.
const KEYS: [&str; 16] = [
    "k",
    "restitution",
    "stiffness",
    "friction",
    "youngs_modulus",
    "shear_modulus",
    "tensile_strength",
    "shear_strength",
    "cohesion",
    "friction_angle",
    "knots",
    "scheme",
    "exponent",
    "min_duration",
    "neck_length",
    "bogus",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_text_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = LawRegistry::new().bundle_from_str(&text, LawBundle::snow_default());
        let _ = toml::from_str::<CompressionSpec>(&text);
    }

    #[test]
    fn any_keys_of_any_kind_never_panic(
        slot in 0usize..Slot::ALL.len(),
        kind in 0usize..8,
        keys in prop::collection::vec((0usize..KEYS.len(), value()), 0..6),
        spec_keys in prop::collection::vec((0usize..6, value()), 0..4),
    ) {
        let registry = LawRegistry::new();
        let slot = Slot::ALL[slot];
        let kinds = registry.kinds(slot);
        let kind = kinds[kind % kinds.len()].clone();
        let mut text = format!("[{}]\nkind = \"{kind}\"\n", slot.section());
        let mut seen = std::collections::BTreeSet::new();
        for (k, v) in &keys {
            if seen.insert(*k) {
                text.push_str(&format!("{} = {v}\n", KEYS[*k]));
            }
        }
        let _ = registry.bundle_from_str(&text, LawBundle::snow_default());
        let names = ["strain_rate", "final_strain", "temperature_celsius", "time_scale", "slow_law_interval", "age"];
        let mut spec = String::new();
        let mut seen = std::collections::BTreeSet::new();
        for (k, v) in &spec_keys {
            if seen.insert(*k) {
                spec.push_str(&format!("{} = {v}\n", names[*k]));
            }
        }
        if let Ok(parsed) = toml::from_str::<CompressionSpec>(&spec) {
            // a spec that parses is checked, not run
            let _ = snow_lab::advisor::advise(&parsed, 0.02);
        }
    }
}
