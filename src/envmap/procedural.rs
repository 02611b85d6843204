//! Procedural envmaps: uniform, black, sky + sun, studio softboxes, seeded random lobes.
//! Usable by name from the CLI: `sky`, `sky:elev=30,azim=120,size=2,sun=40,sky=1`,
//! `studio:n=3`, `random:seed=7`, `uniform:1.5`, `black`.

use super::{direction, Envmap, EnvmapError};
use crate::math::Rng;
use glam::Vec3;
use std::collections::BTreeMap;

/// Source resolution of generated maps (width; height is half).
pub const DEFAULT_RES: usize = 256;

pub fn uniform(rgb: [f32; 3], width: usize) -> Envmap {
    Envmap::new(width, width / 2, rgb)
}

/// Add a disc light of angular radius `radius_deg` around `dir` whose integral ∫E dω is
/// `power` per channel, spread over the texels whose centres fall inside (the texel under
/// `dir` if none do), so the energy is exact at any size.
pub fn add_disc(env: &mut Envmap, dir: Vec3, radius_deg: f32, power: [f32; 3]) {
    let dir = dir.normalize();
    let cos_r = radius_deg.to_radians().cos();
    let mut texels = Vec::new();
    let mut omega = 0.0f32;
    for r in 0..env.height {
        for c in 0..env.width {
            if env.texel_direction(r, c).dot(dir) >= cos_r {
                texels.push((r, c));
                omega += env.texel_solid_angle(r);
            }
        }
    }
    if texels.is_empty() {
        let (r, c) = env.texel_of(dir);
        texels.push((r, c));
        omega = env.texel_solid_angle(r);
    }
    for (r, c) in texels {
        let t = &mut env.data[r * env.width + c];
        for k in 0..3 {
            t[k] += power[k] / omega;
        }
    }
}

/// Sky gradient (zenith blue, bright horizon, dim ground) plus a sun disc.
/// `elev`/`azim` in degrees (azimuth φ as in the envmap convention: 0 = −Z, 90 = +X).
pub fn sky(elev: f32, azim: f32, size_deg: f32, sun: f32, sky: f32, width: usize) -> Envmap {
    let mut env = Envmap::new(width, width / 2, [0.0; 3]);
    let zenith = Vec3::new(0.25, 0.45, 0.95);
    let horizon = Vec3::new(0.85, 0.9, 1.0);
    let ground = Vec3::new(0.22, 0.19, 0.16);
    for r in 0..env.height {
        for c in 0..env.width {
            let y = env.texel_direction(r, c).y;
            let col = if y >= 0.0 {
                horizon.lerp(zenith, y.powf(0.6))
            } else {
                ground.lerp(horizon * 0.5, (1.0 + y).powi(8))
            };
            env.data[r * env.width + c] = (col * sky).to_array();
        }
    }
    let d = direction((90.0 - elev).to_radians(), azim.to_radians());
    add_disc(&mut env, d, size_deg, [sun * 1.0, sun * 0.93, sun * 0.82]);
    env
}

/// A dark studio with `n` softboxes around the subject (key, fill, rim, ...).
/// `n` soft boxes (1..=6) of a fixed layout, the whole layout turned by `azim` degrees about
/// +Y (a light at azimuth φ moves to φ + azim).
pub fn studio(n: usize, azim: f32, width: usize) -> Envmap {
    let mut env = Envmap::new(width, width / 2, [0.03, 0.03, 0.03]);
    let boxes = [
        (35.0, 140.0, 2.5),
        (15.0, -150.0, 1.0),
        (50.0, 10.0, 1.5),
        (-20.0, 80.0, 0.6),
        (70.0, -60.0, 0.8),
        (5.0, -30.0, 0.4),
    ];
    let turn = azim;
    for &(elev, azim, power) in boxes.iter().cycle().take(n) {
        let d = direction((90.0f32 - elev).to_radians(), (azim as f32 + turn).to_radians());
        add_disc(&mut env, d, 12.0, [power; 3]);
    }
    env
}

/// Seeded random lighting: an ambient gradient and 2-6 coloured lobes of random width.
pub fn random(seed: u64, width: usize) -> Envmap {
    let mut rng = Rng::new(seed);
    let mut env = Envmap::new(width, width / 2, [0.0; 3]);
    let amb_top = Vec3::new(rng.range(0.05, 0.5), rng.range(0.05, 0.5), rng.range(0.05, 0.5));
    let amb_bot = amb_top * rng.range(0.1, 0.6);
    let n = 2 + (rng.next_u64() % 5) as usize;
    let lobes: Vec<(Vec3, f32, Vec3)> = (0..n)
        .map(|_| {
            let mut d = rng.unit_vector();
            d.y = d.y.abs() * 0.8 + 0.1 * d.y;
            let kappa = 10f32.powf(rng.range(0.5, 2.5));
            let col = Vec3::new(rng.range(0.3, 1.0), rng.range(0.3, 1.0), rng.range(0.3, 1.0));
            (d.normalize(), kappa, col * rng.range(1.0, 8.0))
        })
        .collect();
    for r in 0..env.height {
        for c in 0..env.width {
            let d = env.texel_direction(r, c);
            let mut e = amb_bot.lerp(amb_top, 0.5 * (d.y + 1.0));
            for &(ld, kappa, col) in &lobes {
                e += col * (kappa * (d.dot(ld) - 1.0)).exp();
            }
            env.data[r * env.width + c] = e.to_array();
        }
    }
    env
}

fn params(spec: &str) -> (String, BTreeMap<String, String>, Option<String>) {
    let (name, rest) = spec.split_once(':').unwrap_or((spec, ""));
    let mut map = BTreeMap::new();
    let mut bare = None;
    for part in rest.split(',').filter(|s| !s.is_empty()) {
        match part.split_once('=') {
            Some((k, v)) => {
                map.insert(k.trim().to_string(), v.trim().to_string());
            }
            None => bare = Some(part.trim().to_string()),
        }
    }
    (name.trim().to_ascii_lowercase(), map, bare)
}

fn num(
    map: &BTreeMap<String, String>,
    key: &str,
    default: f32,
    lo: f32,
    hi: f32,
    bound: &'static str,
) -> Result<f32, EnvmapError> {
    match map.get(key) {
        None => Ok(default),
        Some(v) => match v.parse::<f32>() {
            Ok(x) if x.is_finite() && (lo..=hi).contains(&x) => Ok(x),
            _ => Err(EnvmapError::Param { field: key.into(), bound, value: v.clone() }),
        },
    }
}

/// The width a preset's spec asks for (its `res`, or the default); None where `res` is not
/// a number (building it reports that).
pub fn width(spec: &str) -> Option<usize> {
    let (_, p, _) = params(spec);
    match p.get("res") {
        None => Some(DEFAULT_RES),
        Some(v) => v.parse::<f32>().ok().filter(|r| r.is_finite() && *r >= 0.0).map(|r| r as usize / 2 * 2),
    }
}

/// Names usable from the CLI.
pub const PRESETS: [&str; 5] = ["sky", "studio", "random", "uniform", "black"];

/// Build a procedural envmap from its name and parameters.
pub fn from_name(spec: &str) -> Result<Envmap, EnvmapError> {
    let env = build(spec)?;
    // A sun of bounded irradiance in a tiny disc can still exceed the texel bound.
    env.check_radiance(&format!("preset {spec:?}"))?;
    Ok(env)
}

fn build(spec: &str) -> Result<Envmap, EnvmapError> {
    let (name, p, bare) = params(spec);
    let known = ["elev", "azim", "size", "sun", "sky", "n", "seed", "res", "value"];
    if let Some(k) = p.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(EnvmapError::Param {
            field: k.clone(),
            bound: "one of elev, azim, size, sun, sky, n, seed, res, value",
            value: p[k].clone(),
        });
    }
    let res = num(&p, "res", DEFAULT_RES as f32, 8.0, 4096.0, "an even number in 8..=4096")? as usize / 2 * 2;
    match name.as_str() {
        "sky" => Ok(sky(
            num(&p, "elev", 40.0, -90.0, 90.0, "in -90..=90 degrees")?,
            num(&p, "azim", 150.0, -360.0, 360.0, "in -360..=360 degrees")?,
            num(&p, "size", 2.0, 0.0, 90.0, "in 0..=90 degrees")?,
            num(&p, "sun", 5.0, 0.0, 1e9, "in 0..=1e9")?,
            num(&p, "sky", 0.5, 0.0, 1e9, "in 0..=1e9")?,
            res,
        )),
        "studio" => Ok(studio(
            num(&p, "n", 3.0, 1.0, 6.0, "in 1..=6")? as usize,
            num(&p, "azim", 0.0, -360.0, 360.0, "in -360..=360 degrees")?,
            res,
        )),
        "random" => {
            let seed = match (p.get("seed"), &bare) {
                (Some(s), _) | (None, Some(s)) => s.parse::<u64>().map_err(|_| EnvmapError::Param {
                    field: "seed".into(),
                    bound: "a non-negative integer",
                    value: s.clone(),
                })?,
                _ => 1,
            };
            Ok(random(seed, res))
        }
        "uniform" => {
            // `uniform:V` is `uniform:value=V`: one spelling, one bound.
            let mut p = p;
            if let Some(b) = &bare {
                if p.insert("value".into(), b.clone()).is_some() {
                    return Err(EnvmapError::Param {
                        field: "value".into(),
                        bound: "given once (positionally or as value=)",
                        value: b.clone(),
                    });
                }
            }
            Ok(uniform([num(&p, "value", 1.0, 0.0, 1e9, "a radiance in 0..=1e9")?; 3], res))
        }
        "black" => Ok(uniform([0.0; 3], res)),
        _ => Err(EnvmapError::UnknownPreset(spec.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `uniform:V` and `uniform:value=V` are one input with one bound: 1e20 is refused by
    /// both spellings, naming the field, the bound and the value.
    #[test]
    fn uniform_value_has_one_bound_in_every_spelling() {
        for spec in ["uniform:1e20", "uniform:value=1e20", "uniform:-1", "uniform:nan", "uniform:inf"] {
            let e = from_name(spec).expect_err(spec).to_string();
            assert!(e.contains("value") && e.contains("0..=1e9"), "{spec}: {e}");
        }
        for (spec, v) in [("uniform:2.5", 2.5f32), ("uniform:value=1e9", 1e9), ("uniform", 1.0)] {
            let m = from_name(spec).unwrap();
            assert_eq!(m.data[0], [v; 3], "{spec}");
        }
        assert!(from_name("uniform:2,value=3").is_err(), "two values");
    }

    #[test]
    fn disc_energy_is_exact() {
        let mut e = Envmap::new(128, 64, [0.0; 3]);
        add_disc(&mut e, Vec3::new(0.3, 0.8, 0.2), 0.25, [5.0; 3]);
        assert!((e.integral()[0] - 5.0).abs() < 1e-4);
        let mut e = Envmap::new(128, 64, [0.0; 3]);
        add_disc(&mut e, Vec3::new(0.3, 0.8, 0.2), 10.0, [5.0; 3]);
        assert!((e.integral()[1] - 5.0).abs() < 1e-4);
    }

    #[test]
    fn names_and_bad_parameters() {
        for n in PRESETS {
            let e = from_name(n).unwrap();
            assert_eq!(e.width, 2 * e.height);
        }
        assert!(from_name("random:seed=3").unwrap() != from_name("random:seed=4").unwrap());
        assert_eq!(from_name("random:3").unwrap(), from_name("random:seed=3").unwrap());
        let err = from_name("sky:elev=200").unwrap_err().to_string();
        assert!(err.contains("elev") && err.contains("-90..=90") && err.contains("200"), "{err}");
        assert!(matches!(from_name("disco"), Err(EnvmapError::UnknownPreset(_))));
        assert!(matches!(from_name("sky:colour=1"), Err(EnvmapError::Param { .. })));
        assert!(matches!(from_name("uniform:-1"), Err(EnvmapError::Param { .. })));
    }
}
