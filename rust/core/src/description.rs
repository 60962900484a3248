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
    Beam,
    ModalAppendage,
}

/// A dimension of a field's shape equal to the element's mode count m
/// (`modal_appendage`: `frequencies_hz` is `[MODES]`, `participation` `[6, MODES]`).
pub const MODES: usize = usize::MAX;

/// One named field of a parameter layout: `size(m)` consecutive values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    /// Shape: `[]` scalar, `[n]` vector, `[3, 3]` matrix (row-major); a
    /// dimension [`MODES`] stands for the element's mode count.
    pub shape: &'static [usize],
}

impl Field {
    /// Number of values the field occupies in an element with `modes` modes.
    pub fn size(&self, modes: usize) -> usize {
        self.dims(modes).iter().product()
    }

    /// The shape with [`MODES`] replaced by `modes`.
    pub fn dims(&self, modes: usize) -> Vec<usize> {
        self.shape.iter().map(|&d| if d == MODES { modes } else { d }).collect()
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
const BEAM: &[Field] = &[
    f("root", &[3]),
    f("axis", &[3]),
    f("normal", &[3]),
    f("length", &[]),
    f("mass_per_length", &[]),
    f("bending", &[]),
    f("bending_2", &[]),
    f("torsion", &[]),
    f("torsion_inertia", &[]),
    f("tip_mass", &[]),
    f("tip_inertia", &[3, 3]),
    f("elements", &[]),
];
/// The beam's parameters that fix its coordinates: its element count and
/// which planes it bends and twists in (offsets into [`BEAM`]).
pub mod beam_layout {
    /// Largest number of finite elements of one beam.
    pub const MAX_ELEMENTS: usize = 2000;
    /// Offset of `elements`.
    pub(crate) const ELEMENTS_SLOT: usize = 25;
    /// Offsets of `bending_2` and `torsion`.
    pub(crate) const BENDING_2_SLOT: usize = 12;
    pub(crate) const TORSION_SLOT: usize = 13;

    /// The element count if `value` is a whole number in 1..=MAX_ELEMENTS.
    pub fn element_count(value: f64) -> Option<usize> {
        (value >= 1.0 && value <= MAX_ELEMENTS as f64 && value.fract() == 0.0).then_some(value as usize)
    }

    /// Names of the raw coordinates of a beam with parameters `p`, node by
    /// node: `w1, dw1, …` along its normal, `v1, dv1, …` along the binormal
    /// when it bends there, `phi1, …` when it twists; empty when `p` is not a
    /// valid beam.
    pub fn coord_names(p: &[f64]) -> Vec<String> {
        let Some(n) = p.get(ELEMENTS_SLOT).copied().and_then(element_count) else {
            return Vec::new();
        };
        let mut names = Vec::new();
        let mut plane = |w: &str| {
            for i in 1..=n {
                names.push(format!("{w}{i}"));
                names.push(format!("d{w}{i}"));
            }
        };
        plane("w");
        if p[BENDING_2_SLOT] > 0.0 {
            plane("v");
        }
        if p[TORSION_SLOT] > 0.0 {
            names.extend((1..=n).map(|i| format!("phi{i}")));
        }
        names
    }
}
const MODAL_APPENDAGE: &[Field] = &[
    f("attach", &[3]),
    f("orientation", &[3, 3]),
    f("mass", &[]),
    f("center_of_mass", &[3]),
    f("inertia", &[3, 3]),
    f("frequencies_hz", &[MODES]),
    f("participation", &[6, MODES]),
];

impl ElementKind {
    /// Every kind, in the canonical element order of a description.
    pub const ALL: [ElementKind; 6] = [
        ElementKind::Hub,
        ElementKind::SolarPanel,
        ElementKind::Platform,
        ElementKind::HingedPanel,
        ElementKind::Beam,
        ElementKind::ModalAppendage,
    ];

    /// The name used in spacecraft files and parameter paths.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Hub => "hub",
            ElementKind::SolarPanel => "solar_panel",
            ElementKind::Platform => "platform",
            ElementKind::HingedPanel => "hinged_panel",
            ElementKind::Beam => "beam",
            ElementKind::ModalAppendage => "modal_appendage",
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
            ElementKind::Beam => BEAM,
            ElementKind::ModalAppendage => MODAL_APPENDAGE,
        }
    }

    /// Number of parameters of one element of this kind with `modes` modes
    /// (`modes` matters only for kinds whose layout has a [`MODES`] dimension).
    pub fn n_params(self, modes: usize) -> usize {
        self.layout().iter().map(|f| f.size(modes)).sum()
    }

    /// The mode count m of an element whose parameter slice has `len` values:
    /// 0 for kinds of fixed size, `None` when `len` fits no m ≥ 1.
    pub fn modes(self, len: usize) -> Option<usize> {
        let fixed = self.n_params(0);
        let per_mode = self.n_params(1) - fixed;
        if per_mode == 0 {
            return Some(0);
        }
        let extra = len.checked_sub(fixed)?;
        (extra > 0 && extra % per_mode == 0).then_some(extra / per_mode)
    }

    /// Number of raw generalized (elastic) coordinates of an element with
    /// parameters `p` (a beam's depend on its `elements` and planes).
    pub fn n_coords(self, p: &[f64]) -> usize {
        self.coord_names(p).len()
    }

    /// Names of the raw coordinates of an element with parameters `p`, for labels.
    pub fn coord_names(self, p: &[f64]) -> Vec<String> {
        let fixed: &[&str] = match self {
            ElementKind::Hub => &[],
            ElementKind::SolarPanel => &["q1", "q2", "q3", "q4", "gamma"],
            ElementKind::Platform => &["qx", "qy", "phix", "phiy", "phiz"],
            ElementKind::HingedPanel => &["beta"],
            ElementKind::Beam => return beam_layout::coord_names(p),
            ElementKind::ModalAppendage => {
                let m = self.modes(p.len()).unwrap_or(0);
                return (1..=m).map(|i| format!("eta{i}")).collect();
            }
        };
        fixed.iter().map(|s| s.to_string()).collect()
    }

    /// The path suffix of parameter `slot` of an element of this kind with
    /// `modes` modes, e.g. `masses[2]`, `inertia[0][1]`.
    pub fn slot_name(self, modes: usize, slot: usize) -> String {
        let mut start = 0;
        for field in self.layout() {
            let len = field.size(modes);
            if slot < start + len {
                let i = slot - start;
                return match field.dims(modes)[..] {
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
            let kind = desc.kinds[j];
            let got = hi.saturating_sub(lo);
            let fits = kind.modes(got).is_some_and(|m| got == kind.n_params(m));
            if hi < lo || hi > desc.params.len() || !fits {
                let per_mode = kind.n_params(1) - kind.n_params(0);
                let need = if per_mode > 0 {
                    format!("{} + {per_mode} m (m >= 1 modes)", kind.n_params(0))
                } else {
                    kind.n_params(0).to_string()
                };
                return Err(CoreError::description(format!("{} needs {need} parameters, got {got}", desc.path(j))));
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
    pub fn from_parts(translation: Translation, kinds: Vec<ElementKind>, parts: &[&[f64]]) -> Result<Self> {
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
            return Err(CoreError::invalid(self.slot_path(j, slot), format!("must be a finite number, got {value}")));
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
        let kind = self.kinds[j];
        let modes = kind.modes(self.element_params(j).len()).unwrap_or(0);
        format!("{}.{}", self.path(j), kind.slot_name(modes, slot))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beam_coordinates_follow_its_planes() {
        use beam_layout::*;
        let beam = ElementKind::Beam;
        assert_eq!(beam.slot_name(0, ELEMENTS_SLOT), "elements");
        assert_eq!(beam.slot_name(0, BENDING_2_SLOT), "bending_2");
        assert_eq!(beam.slot_name(0, TORSION_SLOT), "torsion");
        let mut p = vec![0.0; 26];
        p[ELEMENTS_SLOT] = 2.0;
        assert_eq!(coord_names(&p), ["w1", "dw1", "w2", "dw2"]);
        p[BENDING_2_SLOT] = 1.0;
        p[TORSION_SLOT] = 1.0;
        assert_eq!(beam.coord_names(&p).len(), 10);
        assert_eq!(coord_names(&p)[9], "phi2");
        p[ELEMENTS_SLOT] = 2.5;
        assert!(coord_names(&p).is_empty());
    }

    #[test]
    fn slot_names_follow_the_layout() {
        assert_eq!(ElementKind::SolarPanel.slot_name(0, 11), "masses[1]");
        assert_eq!(ElementKind::Hub.slot_name(0, 2), "inertia[0][1]");
        assert_eq!(ElementKind::Hub.slot_name(0, 9), "inertia[2][2]");
        assert_eq!(ElementKind::Platform.n_params(0), 22);
        assert_eq!(ElementKind::SolarPanel.n_params(0), 23);
        assert_eq!(ElementKind::HingedPanel.n_params(0), 20);
        assert_eq!(ElementKind::Beam.n_params(0), 26);
        assert_eq!(ElementKind::Beam.slot_name(0, 25), "elements");
        assert_eq!(ElementKind::Beam.modes(26), Some(0));
        // 25 fixed values, then 7 per mode: frequencies_hz[m], participation[6][m].
        assert_eq!(ElementKind::ModalAppendage.n_params(2), 39);
        assert_eq!(ElementKind::ModalAppendage.modes(39), Some(2));
        assert_eq!(ElementKind::ModalAppendage.modes(25), None);
        assert_eq!(ElementKind::ModalAppendage.modes(40), None);
        assert_eq!(ElementKind::ModalAppendage.slot_name(2, 26), "frequencies_hz[1]");
        assert_eq!(ElementKind::ModalAppendage.slot_name(2, 30), "participation[1][1]");
    }

    #[test]
    fn structure_errors_are_reported() {
        let hub = [1.0; 10];
        let err = Description::from_parts(Translation::Free, vec![ElementKind::Hub], &[&hub[..9]]);
        assert!(matches!(err, Err(CoreError::InvalidDescription { .. })));
        let mut bad = hub;
        bad[3] = f64::NAN;
        let err = Description::from_parts(Translation::Free, vec![ElementKind::Hub], &[&bad[..]]).unwrap_err();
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
