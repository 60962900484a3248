//! The flat spacecraft description handed over from Python once: element kinds,
//! and each element's parameters as a slice of one `f64` vector in a fixed layout
//! ([`ElementKind::layout`]). Parameter sweeps (the dynamic portrait) address
//! single entries of that vector.

use crate::error::{CoreError, Result};

/// Whether the hub may translate (free-floating craft) or is pinned at its CoM.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Translation {
    /// Generalized coordinates [θ, x, q]: inertia about the system CoM.
    Free,
    /// Generalized coordinates [θ, q]: the paper's eq. 2, hub pinned at its CoM.
    Locked,
}

impl Translation {
    /// Number of rigid-body coordinates: 6 when free, 3 when locked.
    pub fn n_rigid(self) -> usize {
        match self {
            Translation::Free => 6,
            Translation::Locked => 3,
        }
    }

    /// Parse the file's spelling (`"free"` or `"locked"`).
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "free" => Ok(Translation::Free),
            "locked" => Ok(Translation::Locked),
            other => Err(CoreError::invalid(
                "spacecraft.translation",
                format!("must be \"free\" or \"locked\", got {other:?}"),
            )),
        }
    }
}

/// The element kinds, with their file names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    Hub,
    SolarPanel,
    Platform,
    HingedPanel,
}

/// One named field of a parameter layout: `len` consecutive values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    /// Shape: `[]` scalar, `[n]` vector, `[3, 3]` matrix (row-major).
    pub shape: &'static [usize],
}

impl Field {
    /// Number of values the field occupies.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }
}

const fn f(name: &'static str, shape: &'static [usize]) -> Field {
    Field { name, shape }
}

const HUB: &[Field] = &[f("mass", &[]), f("inertia", &[3, 3])];
const SOLAR_PANEL: &[Field] = &[
    f("root", &[3]),
    f("axis", &[3]),
    f("normal", &[3]),
    f("drive_angle_deg", &[]),
    f("masses", &[4]),
    f("lengths", &[4]),
    f("bending", &[4]),
    f("torsion", &[]),
];
const PLATFORM: &[Field] = &[
    f("attach", &[3]),
    f("axis", &[3]),
    f("length", &[]),
    f("bending", &[]),
    f("torsion", &[]),
    f("mass", &[]),
    f("inertia", &[3, 3]),
    f("offset", &[3]),
];
const HINGED_PANEL: &[Field] = &[
    f("hinge", &[3]),
    f("hinge_axis", &[3]),
    f("arm", &[3]),
    f("mass", &[]),
    f("inertia", &[3, 3]),
    f("stiffness", &[]),
];

impl ElementKind {
    /// Every kind, in the canonical element order of a description.
    pub const ALL: [ElementKind; 4] =
        [ElementKind::Hub, ElementKind::SolarPanel, ElementKind::Platform, ElementKind::HingedPanel];

    /// The name used in spacecraft files and parameter paths.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Hub => "hub",
            ElementKind::SolarPanel => "solar_panel",
            ElementKind::Platform => "platform",
            ElementKind::HingedPanel => "hinged_panel",
        }
    }

    /// Parse a file name of a kind.
    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| CoreError::description(format!("unknown element kind {s:?}")))
    }

    /// The parameter layout: fields in order, matrices row-major.
    pub fn layout(self) -> &'static [Field] {
        match self {
            ElementKind::Hub => HUB,
            ElementKind::SolarPanel => SOLAR_PANEL,
            ElementKind::Platform => PLATFORM,
            ElementKind::HingedPanel => HINGED_PANEL,
        }
    }

    /// Number of parameters of one element of this kind.
    pub fn n_params(self) -> usize {
        self.layout().iter().map(Field::len).sum()
    }

    /// Number of raw generalized (elastic) coordinates the element adds.
    pub fn n_coords(self) -> usize {
        match self {
            ElementKind::Hub => 0,
            ElementKind::SolarPanel | ElementKind::Platform => 5,
            ElementKind::HingedPanel => 1,
        }
    }

    /// Names of the raw coordinates, for labels.
    pub fn coord_names(self) -> &'static [&'static str] {
        match self {
            ElementKind::Hub => &[],
            ElementKind::SolarPanel => &["q1", "q2", "q3", "q4", "gamma"],
            ElementKind::Platform => &["qx", "qy", "phix", "phiy", "phiz"],
            ElementKind::HingedPanel => &["beta"],
        }
    }

    /// The path suffix of parameter `slot` of this kind, e.g. `masses[2]`,
    /// `inertia[0][1]`.
    pub fn slot_name(self, slot: usize) -> String {
        let mut start = 0;
        for field in self.layout() {
            let len = field.len();
            if slot < start + len {
                let i = slot - start;
                return match field.shape {
                    [] => field.name.to_string(),
                    [_] => format!("{}[{i}]", field.name),
                    [_, c] => format!("{}[{}][{}]", field.name, i / c, i % c),
                    _ => format!("{}[{i}]", field.name),
                };
            }
            start += len;
        }
        format!("<slot {slot}>")
    }
}

/// A validated flat description: kinds, parameter offsets, parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    pub translation: Translation,
    kinds: Vec<ElementKind>,
    offsets: Vec<usize>,
    params: Vec<f64>,
}

impl Description {
    /// Check the structure of a flat description: one hub first, offsets
    /// consistent with every kind's layout, all values finite.
    pub fn new(
        translation: Translation,
        kinds: Vec<ElementKind>,
        offsets: Vec<usize>,
        params: Vec<f64>,
    ) -> Result<Self> {
        if kinds.first() != Some(&ElementKind::Hub) {
            return Err(CoreError::description("the first element must be the hub"));
        }
        if kinds.iter().filter(|k| **k == ElementKind::Hub).count() != 1 {
            return Err(CoreError::description("exactly one hub is required"));
        }
        if offsets.len() != kinds.len() + 1 || offsets[0] != 0 {
            return Err(CoreError::description(format!(
                "offsets must have {} entries starting at 0, got {}",
                kinds.len() + 1,
                offsets.len()
            )));
        }
        if *offsets.last().unwrap_or(&0) != params.len() {
            return Err(CoreError::description("offsets do not end at the parameter count"));
        }
        let desc = Description { translation, kinds, offsets, params };
        for j in 0..desc.kinds.len() {
            let (lo, hi) = (desc.offsets[j], desc.offsets[j + 1]);
            if hi < lo || hi > desc.params.len() || hi - lo != desc.kinds[j].n_params() {
                return Err(CoreError::description(format!(
                    "{} needs {} parameters, got {}",
                    desc.path(j),
                    desc.kinds[j].n_params(),
                    hi.saturating_sub(lo)
                )));
            }
            if let Some(i) = desc.params[lo..hi].iter().position(|v| !v.is_finite()) {
                return Err(CoreError::invalid(
                    desc.slot_path(j, i),
                    format!("must be a finite number, got {}", desc.params[lo + i]),
                ));
            }
        }
        Ok(desc)
    }

    /// Build from per-element parameter slices (tests, examples).
    pub fn from_parts(
        translation: Translation,
        kinds: Vec<ElementKind>,
        parts: &[&[f64]],
    ) -> Result<Self> {
        let mut offsets = vec![0];
        let mut params = Vec::new();
        for p in parts {
            params.extend_from_slice(p);
            offsets.push(params.len());
        }
        Self::new(translation, kinds, offsets, params)
    }

    /// Element kinds in order.
    pub fn kinds(&self) -> &[ElementKind] {
        &self.kinds
    }

    /// The flat parameter vector.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// Parameters of element `j`.
    pub fn element_params(&self, j: usize) -> &[f64] {
        &self.params[self.offsets[j]..self.offsets[j + 1]]
    }

    /// Which element owns flat parameter `index`, and its slot within the element.
    pub fn locate(&self, index: usize) -> Option<(usize, usize)> {
        let j = self.offsets.partition_point(|&o| o <= index).checked_sub(1)?;
        (j < self.kinds.len()).then(|| (j, index - self.offsets[j]))
    }

    /// Overwrite one flat parameter (portrait sweeps). Rejects non-finite values.
    pub fn set(&mut self, index: usize, value: f64) -> Result<()> {
        let (j, slot) = self
            .locate(index)
            .ok_or_else(|| CoreError::description(format!("parameter index {index} out of range")))?;
        if !value.is_finite() {
            return Err(CoreError::invalid(
                self.slot_path(j, slot),
                format!("must be a finite number, got {value}"),
            ));
        }
        self.params[index] = value;
        Ok(())
    }

    /// The file path of element `j`: `hub`, `solar_panel[1]`, ...
    pub fn path(&self, j: usize) -> String {
        let kind = self.kinds[j];
        if kind == ElementKind::Hub {
            return "hub".to_string();
        }
        let i = self.kinds[..j].iter().filter(|k| **k == kind).count();
        format!("{}[{i}]", kind.name())
    }

    /// The file path of parameter `slot` of element `j`: `solar_panel[1].masses[2]`.
    pub fn slot_path(&self, j: usize, slot: usize) -> String {
        format!("{}.{}", self.path(j), self.kinds[j].slot_name(slot))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slot_names_follow_the_layout() {
        assert_eq!(ElementKind::SolarPanel.slot_name(11), "masses[1]");
        assert_eq!(ElementKind::Hub.slot_name(2), "inertia[0][1]");
        assert_eq!(ElementKind::Hub.slot_name(9), "inertia[2][2]");
        assert_eq!(ElementKind::Platform.n_params(), 22);
        assert_eq!(ElementKind::SolarPanel.n_params(), 23);
        assert_eq!(ElementKind::HingedPanel.n_params(), 20);
    }

    #[test]
    fn structure_errors_are_reported() {
        let hub = [1.0; 10];
        let err = Description::from_parts(Translation::Free, vec![ElementKind::Hub], &[&hub[..9]]);
        assert!(matches!(err, Err(CoreError::InvalidDescription { .. })));
        let mut bad = hub;
        bad[3] = f64::NAN;
        let err = Description::from_parts(Translation::Free, vec![ElementKind::Hub], &[&bad[..]])
            .unwrap_err();
        assert_eq!(err.to_string(), "hub.inertia[0][2]: must be a finite number, got NaN");
    }

    #[test]
    fn locate_maps_flat_indices_to_elements() {
        let hub = [1.0; 10];
        let hp = [1.0; 20];
        let d = Description::from_parts(
            Translation::Free,
            vec![ElementKind::Hub, ElementKind::HingedPanel, ElementKind::HingedPanel],
            &[&hub[..], &hp[..], &hp[..]],
        )
        .unwrap();
        assert_eq!(d.locate(0), Some((0, 0)));
        assert_eq!(d.locate(10), Some((1, 0)));
        assert_eq!(d.locate(49), Some((2, 19)));
        assert_eq!(d.locate(50), None);
        assert_eq!(d.slot_path(2, 19), "hinged_panel[1].stiffness");
    }
}
