//! The per-frame knobs that trade speed for accuracy, their presets and their validation: the
//! one place the CLI, the wire (`Knobs` in the proto), `relit bench` and `relit bench trade`
//! turn "a preset, then explicit overrides" into [`Knobs`]. Both backends read the same
//! `Knobs` through [`super::FrameState`], so a knob means the same on the CPU and the GPU.

use super::RenderError;

/// Visibility knob.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VisMode {
    /// No visibility: h = 1 everywhere (no shadows in the features).
    Off,
    /// Traced on a grid f× coarser per axis than the light grid (1 = exact); each fine cell
    /// takes the bit of the coarse direction it lies in.
    Grid(usize),
    /// Traced on a grid f× coarser, then refined to the light grid where neighbouring coarse
    /// bits disagree (shadow boundaries).
    Adaptive(usize),
}

impl VisMode {
    pub fn factor(self) -> Option<usize> {
        match self {
            VisMode::Off => None,
            VisMode::Grid(f) | VisMode::Adaptive(f) => Some(f),
        }
    }
    /// Factor of the bit layout the shading reads (adaptive output is at full resolution).
    pub fn shading_factor(self) -> Option<usize> {
        match self {
            VisMode::Off => None,
            VisMode::Grid(f) => Some(f),
            VisMode::Adaptive(_) => Some(1),
        }
    }
    /// Parse `off`, `full`, `grid/F` or `adaptive/F`.
    pub fn parse(s: &str) -> Result<VisMode, RenderError> {
        let bad = || RenderError::Knob {
            field: "visibility",
            bound: "off, full, grid/F or adaptive/F with F in 1..=8",
            value: format!("{s:?}"),
        };
        let factor = |f: &str| f.parse::<usize>().ok().filter(|f| (1..=8).contains(f)).ok_or_else(bad);
        match s {
            "off" => Ok(VisMode::Off),
            "full" => Ok(VisMode::Grid(1)),
            _ => match s.split_once('/') {
                Some(("grid", f)) => Ok(VisMode::Grid(factor(f)?)),
                Some(("adaptive", f)) => Ok(VisMode::Adaptive(factor(f)?)),
                _ => Err(bad()),
            },
        }
    }
    pub fn name(self) -> String {
        match self {
            VisMode::Off => "off".into(),
            VisMode::Grid(1) => "full".into(),
            VisMode::Grid(f) => format!("grid/{f}"),
            VisMode::Adaptive(f) => format!("adaptive/{f}"),
        }
    }
}

/// Per-frame knobs that trade speed for accuracy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knobs {
    /// How visibility is traced.
    pub visibility: VisMode,
    /// Recompute visibility every N frames (reused in between; 1 = every frame).
    pub vis_every: u32,
    /// Specular sub-samples per cell axis (1 = cell centres only).
    pub spec_sub: usize,
    /// Ray-march step as a fraction of the voxel size.
    pub step: f32,
    /// Early-termination transmittance.
    pub t_min: f32,
    /// Reuse the traced visibility while no vertex of any hand has moved more than this many
    /// metres since it was traced (0 = retrace whenever the pose changes).
    pub vis_tolerance: f32,
    /// Leave out primitives outside the view frustum (the image is the same either way; off
    /// only to measure the saving).
    pub cull: bool,
    /// Sharp lights: the light grid's `sharp` brightest cells are shaded at every texel, with
    /// visibility traced from each texel's point, instead of at the coarse mesh's vertices
    /// and interpolated (0: none; [`crate::features::sharp`]). Needs visibility on.
    pub sharp: usize,
}

impl Default for Knobs {
    fn default() -> Self {
        Knobs {
            visibility: VisMode::Grid(1),
            vis_every: 1,
            spec_sub: 2,
            step: 0.5,
            t_min: 1e-3,
            vis_tolerance: 0.0,
            cull: true,
            sharp: 0,
        }
    }
}

impl Knobs {
    pub fn validate(&self) -> Result<(), RenderError> {
        let knob = |field, bound, value: String| Err(RenderError::Knob { field, bound, value });
        if let Some(f) = self.visibility.factor() {
            if !(1..=8).contains(&f) {
                return knob("visibility", "in 1..=8", f.to_string());
            }
        }
        if self.vis_every == 0 || self.vis_every > 1000 {
            return knob("vis_every", "in 1..=1000", self.vis_every.to_string());
        }
        if !(1..=8).contains(&self.spec_sub) {
            return knob("spec_sub", "in 1..=8", self.spec_sub.to_string());
        }
        if !(self.step.is_finite() && (0.05..=4.0).contains(&self.step)) {
            return knob("step", "in 0.05..=4 voxels", self.step.to_string());
        }
        if !(self.vis_tolerance.is_finite() && (0.0..=0.05).contains(&self.vis_tolerance)) {
            return knob("vis_tolerance", "in 0..=0.05 m", self.vis_tolerance.to_string());
        }
        if !(self.t_min.is_finite() && (0.0..0.5).contains(&self.t_min)) {
            return knob("t_min", "in 0..0.5", self.t_min.to_string());
        }
        if self.sharp > crate::features::sharp::MAX_SHARP {
            return knob("sharp", "in 0..=16", self.sharp.to_string());
        }
        Ok(())
    }
}

/// A named operating point: what `--preset` and the wire's `Knobs.preset` select.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    pub name: &'static str,
    pub knobs: Knobs,
}

/// The presets, picked from the trade table (README, "Speed against accuracy"; presets are
/// for sessions, so `relit bench trade` measures them on a moving hand, like its update_rate
/// rows, averaged over the update schedule's phases). Since each visibility direction points
/// at its cells' energy centroid, a coarse grid's shadows fall where the light is: grid/2
/// costs the student 1 % of its error against the truth (6.23 against 6.16 MSE×10³ at 128²)
/// for a quarter of the directions, grid/4 5 % for a sixteenth. So every preset traces a
/// coarse grid, and they trade its factor, the update rate and the specular sub-samples; all
/// march at the 1-voxel step (+0.3 % at 128², about half the march at 256²).
pub const PRESETS: [Preset; 3] = [
    // More accurate than physics-only colour at full visibility (6.62 against 7.51): the
    // light grid's directions four cells at a time, retraced every fourth frame, one
    // specular sample per cell.
    Preset {
        name: "fast",
        knobs: Knobs {
            visibility: VisMode::Grid(4),
            vis_every: 4,
            spec_sub: 1,
            step: 1.0,
            t_min: 1e-3,
            vis_tolerance: 0.0,
            cull: true,
            sharp: 0,
        },
    },
    // Two cells at a time, retraced every fourth frame, one specular sample per cell: between
    // `fast` and `quality` in error (6.34).
    Preset {
        name: "balanced",
        knobs: Knobs {
            visibility: VisMode::Grid(2),
            vis_every: 4,
            spec_sub: 1,
            step: 1.0,
            t_min: 1e-3,
            vis_tolerance: 0.0,
            cull: true,
            sharp: 0,
        },
    },
    // The default's error within 0.5 % (6.19): two cells at a time, retraced every second
    // frame, the default's 2×2 specular sub-samples.
    Preset {
        name: "quality",
        knobs: Knobs {
            visibility: VisMode::Grid(2),
            vis_every: 2,
            spec_sub: 2,
            step: 1.0,
            t_min: 1e-3,
            vis_tolerance: 0.0,
            cull: true,
            sharp: 0,
        },
    },
];

/// The preset called `name`.
pub fn preset(name: &str) -> Result<Preset, RenderError> {
    PRESETS.iter().find(|p| p.name == name).copied().ok_or_else(|| RenderError::Knob {
        field: "preset",
        bound: "fast, balanced or quality",
        value: format!("{name:?}"),
    })
}

/// "A preset, then explicit overrides", as the CLI's flags and the wire's `Knobs` give them
/// (`None`: keep the preset's value). Units are the user's: the tolerance in millimetres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KnobOverrides {
    pub preset: Option<String>,
    pub visibility: Option<String>,
    pub vis_every: Option<u32>,
    pub spec_sub: Option<usize>,
    pub step: Option<f32>,
    pub vis_tolerance_mm: Option<f32>,
    pub sharp: Option<usize>,
}

impl KnobOverrides {
    /// The knobs, validated, and the name of what they are: the preset's name (or "default"),
    /// or "custom" when an override changed a value.
    pub fn resolve(&self) -> Result<(Knobs, String), RenderError> {
        self.resolve_for(0)
    }

    /// [`resolve`](Self::resolve) for a colour model trained on features with `model_sharp`
    /// sharp lights ([`ColourModel::sharp`](super::ColourModel::sharp)): that is the
    /// preset's `sharp` (a student is fed what it learnt from), unless overridden.
    pub fn resolve_for(&self, model_sharp: usize) -> Result<(Knobs, String), RenderError> {
        let (mut base, name) = match &self.preset {
            Some(p) => {
                let p = preset(p)?;
                (p.knobs, p.name)
            }
            None => (Knobs::default(), "default"),
        };
        base.sharp = model_sharp;
        let mut k = base;
        if let Some(v) = &self.visibility {
            k.visibility = VisMode::parse(v)?;
        }
        if let Some(n) = self.vis_every {
            k.vis_every = n;
        }
        if let Some(n) = self.spec_sub {
            k.spec_sub = n;
        }
        if let Some(s) = self.step {
            k.step = s;
        }
        if let Some(n) = self.sharp {
            k.sharp = n;
        }
        if let Some(t) = self.vis_tolerance_mm {
            if !t.is_finite() {
                return Err(RenderError::Knob {
                    field: "vis_tolerance_mm",
                    bound: "finite in 0..=50 mm",
                    value: t.to_string(),
                });
            }
            k.vis_tolerance = t / 1000.0;
        }
        k.validate()?;
        Ok((k, if k == base { name.into() } else { "custom".into() }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_resolve_and_unknown_ones_are_refused() {
        for p in PRESETS {
            assert_eq!(preset(p.name).unwrap(), p);
            p.knobs.validate().unwrap();
        }
        let e = preset("ludicrous").unwrap_err().to_string();
        assert!(e.contains("`knobs.preset`") && e.contains("ludicrous"), "{e}");
    }

    #[test]
    fn overrides_apply_over_the_preset_and_name_the_result() {
        let none = KnobOverrides::default().resolve().unwrap();
        assert_eq!(none, (Knobs::default(), "default".into()));
        let fast = KnobOverrides { preset: Some("fast".into()), ..Default::default() }.resolve().unwrap();
        assert_eq!(fast, (PRESETS[0].knobs, "fast".into()));
        // An override equal to the preset's value keeps the preset's name.
        let same = KnobOverrides { preset: Some("fast".into()), spec_sub: Some(1), ..Default::default() };
        assert_eq!(same.resolve().unwrap().1, "fast");
        let o = KnobOverrides {
            preset: Some("fast".into()),
            visibility: Some("adaptive/2".into()),
            vis_every: Some(3),
            spec_sub: Some(2),
            step: Some(0.25),
            vis_tolerance_mm: Some(2.0),
            sharp: Some(4),
        };
        let (k, name) = o.resolve().unwrap();
        assert_eq!(name, "custom");
        assert_eq!(k.visibility, VisMode::Adaptive(2));
        assert_eq!((k.vis_every, k.spec_sub, k.step, k.sharp), (3, 2, 0.25, 4));
        assert!((k.vis_tolerance - 0.002).abs() < 1e-9, "millimetres become metres once");
    }

    /// A colour model's sharp lights are the preset's value: unset keeps them (and the
    /// preset's name), an override, 0 included, replaces them.
    #[test]
    fn a_models_sharp_lights_are_the_presets_value() {
        for preset in [None, Some("fast"), Some("quality")] {
            let o = KnobOverrides { preset: preset.map(String::from), ..Default::default() };
            let (plain, name) = o.resolve().unwrap();
            let (k, n) = o.resolve_for(4).unwrap();
            assert_eq!((k, n.as_str()), (Knobs { sharp: 4, ..plain }, name.as_str()));
            let off = KnobOverrides { sharp: Some(0), ..o.clone() }.resolve_for(4).unwrap();
            assert_eq!((off.0, off.1.as_str()), (plain, "custom"));
        }
    }

    #[test]
    fn every_bad_knob_names_its_field_bound_and_value() {
        let cases: [(KnobOverrides, &str, &str); 8] = [
            (KnobOverrides { visibility: Some("grid/9".into()), ..Default::default() }, "visibility", "grid/9"),
            (KnobOverrides { visibility: Some("sometimes".into()), ..Default::default() }, "visibility", "sometimes"),
            (KnobOverrides { vis_every: Some(0), ..Default::default() }, "vis_every", "1..=1000"),
            (KnobOverrides { spec_sub: Some(9), ..Default::default() }, "spec_sub", "9"),
            (KnobOverrides { step: Some(f32::NAN), ..Default::default() }, "step", "NaN"),
            (KnobOverrides { vis_tolerance_mm: Some(51.0), ..Default::default() }, "vis_tolerance", "0.051"),
            (KnobOverrides { vis_tolerance_mm: Some(f32::INFINITY), ..Default::default() }, "vis_tolerance_mm", "inf"),
            (KnobOverrides { sharp: Some(17), ..Default::default() }, "sharp", "17"),
        ];
        for (o, field, value) in cases {
            let e = o.resolve().unwrap_err();
            let RenderError::Knob { field: f, .. } = &e else { panic!("{e:?}") };
            assert_eq!(*f, field);
            let msg = e.to_string();
            assert!(msg.contains(&format!("`knobs.{field}`")) && msg.contains(value), "{msg}");
        }
    }

    #[test]
    fn visibility_names_round_trip() {
        for m in [VisMode::Off, VisMode::Grid(1), VisMode::Grid(4), VisMode::Adaptive(2)] {
            assert_eq!(VisMode::parse(&m.name()).unwrap(), m);
        }
    }
}
