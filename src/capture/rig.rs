//! The light-stage rig: a dome of point lights (Fibonacci sphere, grouped five by five with
//! their neighbours) and cameras on a sphere looking at the centre, calibrated as OpenCV
//! K [R | t]. Like a real rig, every LED has its own calibrated intensity and tint.

use crate::camera::Camera;
use crate::math::Rng;
use glam::{Mat3, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigLight {
    pub position: [f32; 3],
    /// Radiant intensity per channel: irradiance I / d² at distance d.
    pub intensity: [f32; 3],
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigCamera {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Intrinsics, row-major [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].
    #[serde(rename = "K")]
    pub k: [[f32; 3]; 3],
    /// World → camera rotation, row-major (OpenCV: x_cam = R x_world + t, +Z forward, y down).
    #[serde(rename = "R")]
    pub r: [[f32; 3]; 3],
    pub t: [f32; 3],
}

impl RigCamera {
    pub fn from_camera(name: String, c: &Camera) -> RigCamera {
        let (k, r, t) = c.to_opencv();
        let rows = |m: Mat3| {
            let t = m.transpose();
            [t.x_axis.to_array(), t.y_axis.to_array(), t.z_axis.to_array()]
        };
        RigCamera { name, width: c.width, height: c.height, k: rows(k), r: rows(r), t: t.to_array() }
    }
    pub fn camera(&self) -> Result<Camera, crate::camera::CameraError> {
        let m = |a: [[f32; 3]; 3]| Mat3::from_cols_array_2d(&a).transpose();
        Camera::from_opencv(m(self.k), m(self.r), Vec3::from_array(self.t), self.width, self.height)
    }
}

/// Rig geometry knobs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigSpec {
    pub lights: usize,
    pub light_radius: f32,
    pub cameras: usize,
    pub camera_radius: f32,
    pub width: u32,
    pub height: u32,
    /// Vertical field of view of every camera, degrees.
    pub fov: f32,
    pub seed: u64,
}

impl Default for RigSpec {
    fn default() -> Self {
        RigSpec {
            lights: 460,
            light_radius: 1.1,
            cameras: 8,
            camera_radius: 0.6,
            width: 128,
            height: 128,
            fov: 24.0,
            seed: 7,
        }
    }
}

/// Points on a sphere by the golden-angle spiral; consecutive indices are neighbours.
fn fibonacci(n: usize, i: usize) -> Vec3 {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let a = golden * i as f32;
    Vec3::new(r * a.cos(), y, r * a.sin())
}

/// The dome: `n` lights of nominal irradiance 1 at the centre, each with a calibration
/// offset of up to ±6 % in intensity and a slight tint.
pub fn dome(spec: &RigSpec) -> Vec<RigLight> {
    let mut rng = Rng::new(spec.seed ^ 0x11);
    (0..spec.lights)
        .map(|i| {
            let p = fibonacci(spec.lights, i) * spec.light_radius;
            let gain = spec.light_radius * spec.light_radius * rng.range(0.94, 1.06);
            let tint = [rng.range(0.98, 1.02), 1.0, rng.range(0.96, 1.03)];
            RigLight { position: p.to_array(), intensity: tint.map(|t| t * gain) }
        })
        .collect()
}

/// Groups of `size` neighbouring lights (the paper lights 5 at a time for brightness):
/// greedily, the first ungrouped light (in index order) with its nearest ungrouped ones.
pub fn groups(lights: &[RigLight], size: usize) -> Vec<Vec<u32>> {
    let size = size.max(1);
    let pos: Vec<Vec3> = lights.iter().map(|l| Vec3::from_array(l.position)).collect();
    let mut free = vec![true; lights.len()];
    let mut out = Vec::new();
    for seed in 0..lights.len() {
        if !free[seed] {
            continue;
        }
        let mut near: Vec<usize> = (0..lights.len()).filter(|&k| free[k] && k != seed).collect();
        near.sort_by(|&a, &b| {
            pos[a].distance_squared(pos[seed]).total_cmp(&pos[b].distance_squared(pos[seed])).then(a.cmp(&b))
        });
        let mut g = vec![seed as u32];
        g.extend(near.iter().take(size - 1).map(|&k| k as u32));
        for &k in &g {
            free[k as usize] = false;
        }
        g.sort_unstable();
        out.push(g);
    }
    out
}

/// Cameras spread over a sphere (avoiding the poles), looking at the centre.
pub fn cameras(spec: &RigSpec) -> Vec<RigCamera> {
    (0..spec.cameras)
        .map(|i| {
            // Spiral over latitudes −60°..60° so no camera looks straight along ±Y.
            let d = fibonacci(spec.cameras, i);
            let d = Vec3::new(d.x, d.y * 0.87, d.z).normalize();
            let eye = d * spec.camera_radius;
            let up = if d.y.abs() > 0.95 { Vec3::Z } else { Vec3::Y };
            let cam = Camera::look_at(eye, Vec3::ZERO, up, spec.fov, spec.width, spec.height).expect("rig camera");
            RigCamera::from_camera(format!("cam{i:02}"), &cam)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dome_and_cameras() {
        let spec = RigSpec::default();
        let l = dome(&spec);
        assert_eq!(l.len(), 460);
        for x in &l {
            let d = Vec3::from_array(x.position).length();
            assert!((d - 1.1).abs() < 1e-4);
            let e = x.intensity[1] / (d * d);
            assert!((0.94..=1.06).contains(&e));
        }
        let g = groups(&l, 5);
        assert_eq!(g.len(), 92);
        assert!(g.iter().all(|x| x.len() == 5));
        // Grouped lights are neighbours: most groups span less than ~25°; stragglers left
        // for the last groups may be farther apart.
        let tight = g
            .iter()
            .filter(|grp| {
                let a = Vec3::from_array(l[grp[0] as usize].position).normalize();
                grp.iter().all(|&k| a.dot(Vec3::from_array(l[k as usize].position).normalize()) > 0.9)
            })
            .count();
        assert!(tight >= 80, "{tight} of 92 groups are tight");
        for c in cameras(&spec) {
            let cam = c.camera().unwrap();
            // Every camera sees the rig centre in the middle of its image.
            let (u, v, z) = cam.project(glam::Vec3A::ZERO).unwrap();
            assert!((u - 64.0).abs() < 0.5 && (v - 64.0).abs() < 0.5 && (z - 0.6).abs() < 1e-3);
        }
    }
}
