//! Reading the benches' flat example files (written by `benches/flat_format.py`).
#![allow(dead_code)]

use flexcraft_core::{Description, ElementKind, Translation};

/// Parse `benches/data/<name>.flat`.
pub fn load(name: &str) -> Description {
    let path = format!("{}/../../benches/data/{name}.flat", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let translation = Translation::parse(lines.next().expect("translation line")).expect("translation");
    let mut kinds = Vec::new();
    let mut parts: Vec<Vec<f64>> = Vec::new();
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let mut words = line.split_whitespace();
        kinds.push(ElementKind::parse(words.next().expect("kind")).expect("known kind"));
        parts.push(words.map(|w| w.parse().expect("number")).collect());
    }
    let slices: Vec<&[f64]> = parts.iter().map(|p| p.as_slice()).collect();
    Description::from_parts(translation, kinds, &slices).expect("valid example")
}

/// Names of the bundled examples with bench data.
pub const EXAMPLES: [&str; 3] = ["eo_smallsat", "geo_comsat", "station"];
