//! Pinhole cameras with asymmetric frusta.
//!
//! Internally a camera is its pose in the world in the OpenXR view convention (looking along
//! its −Z, +Y up, +X right) plus pixel intrinsics (fx, fy, cx, cy) with pixel (0, 0) at the
//! top-left corner and y growing downwards. Pixel (u, v) (continuous; centres at +0.5) looks
//! along (x, y, z) = ((u − cx)/fx, −(v − cy)/fy, −1) in camera space.
//!
//! * From OpenXR: `XrPosef` (position, orientation) and `XrFovf` angles (left < 0 < right,
//!   down < 0 < up, radians): fx = W / (tan r − tan l), cx = −tan l · fx,
//!   fy = H / (tan u − tan d), cy = tan u · fy.
//! * From OpenCV: K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] and x_cam = R x_world + t, camera
//!   looking along +Z with y down. Its axes map to ours by diag(1, −1, −1).

use glam::{Affine3A, Mat3, Quat, Vec3, Vec3A};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CameraError {
    #[error("`{field}` must be {bound}, got {value}")]
    Bound { field: &'static str, bound: &'static str, value: String },
}

impl CameraError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            CameraError::Bound { .. } => "bound",
        }
    }
}

pub const MAX_RESOLUTION: u32 = 8192;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fov {
    pub left: f32,
    pub right: f32,
    pub up: f32,
    pub down: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub width: u32,
    pub height: u32,
    pub world_from_cam: Affine3A,
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
}

fn check_res(width: u32, height: u32) -> Result<(), CameraError> {
    for (field, v) in [("width", width), ("height", height)] {
        if v == 0 || v > MAX_RESOLUTION {
            return Err(CameraError::Bound { field, bound: "in 1..=8192", value: v.to_string() });
        }
    }
    Ok(())
}

impl Camera {
    /// From an OpenXR view: pose and field-of-view angles (radians).
    pub fn from_openxr(
        position: Vec3,
        orientation: Quat,
        fov: Fov,
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        check_res(width, height)?;
        if !position.is_finite() {
            return Err(CameraError::Bound { field: "pose.position", bound: "finite", value: format!("{position:?}") });
        }
        if !crate::math::quat_is_valid(orientation) {
            return Err(CameraError::Bound {
                field: "pose.orientation",
                bound: "a finite non-zero quaternion",
                value: format!("{orientation:?}"),
            });
        }
        let lim = 1.55; // ~89°: beyond that tan blows up
        for (field, v) in [("fov.left", fov.left), ("fov.right", fov.right), ("fov.up", fov.up), ("fov.down", fov.down)]
        {
            if !v.is_finite() || v.abs() > lim {
                return Err(CameraError::Bound { field, bound: "finite, within ±1.55 rad", value: v.to_string() });
            }
        }
        if fov.right <= fov.left {
            return Err(CameraError::Bound {
                field: "fov.right",
                bound: "greater than fov.left",
                value: fov.right.to_string(),
            });
        }
        if fov.up <= fov.down {
            return Err(CameraError::Bound {
                field: "fov.up",
                bound: "greater than fov.down",
                value: fov.up.to_string(),
            });
        }
        let (tl, tr, tu, td) = (fov.left.tan(), fov.right.tan(), fov.up.tan(), fov.down.tan());
        let fx = width as f32 / (tr - tl);
        let fy = height as f32 / (tu - td);
        Ok(Camera {
            width,
            height,
            world_from_cam: Affine3A::from_rotation_translation(orientation.normalize(), position),
            fx,
            fy,
            cx: -tl * fx,
            cy: tu * fy,
        })
    }

    /// From OpenCV-style K [R | t] (x_cam = R x_world + t, camera looks along +Z, y down).
    pub fn from_opencv(k: Mat3, r: Mat3, t: Vec3, width: u32, height: u32) -> Result<Camera, CameraError> {
        check_res(width, height)?;
        // Mat3 is column-major: k.col(0).x = fx, k.col(1).y = fy, k.col(2) = (cx, cy, 1).
        let (fx, fy, cx, cy) = (k.x_axis.x, k.y_axis.y, k.z_axis.x, k.z_axis.y);
        for (field, v) in [("K.fx", fx), ("K.fy", fy)] {
            if !v.is_finite() || v <= 0.0 {
                return Err(CameraError::Bound { field, bound: "finite and > 0", value: v.to_string() });
            }
        }
        if !cx.is_finite() || !cy.is_finite() || !t.is_finite() {
            return Err(CameraError::Bound { field: "K/t", bound: "finite", value: format!("{cx} {cy} {t:?}") });
        }
        if (r.determinant() - 1.0).abs() > 1e-3 || !r.is_finite() {
            return Err(CameraError::Bound {
                field: "R",
                bound: "a rotation (det 1)",
                value: r.determinant().to_string(),
            });
        }
        // world_from_cv = [Rᵀ | −Rᵀ t]; ours = world_from_cv · diag(1, −1, −1).
        let flip = Mat3::from_diagonal(Vec3::new(1.0, -1.0, -1.0));
        let rot = r.transpose() * flip;
        let pos = -(r.transpose() * t);
        Ok(Camera { width, height, world_from_cam: Affine3A::from_mat3_translation(rot, pos), fx, fy, cx, cy })
    }

    /// OpenCV K, R, t of this camera (the inverse of `from_opencv`).
    pub fn to_opencv(&self) -> (Mat3, Mat3, Vec3) {
        let flip = Mat3::from_diagonal(Vec3::new(1.0, -1.0, -1.0));
        let rot = Mat3::from(self.world_from_cam.matrix3) * flip;
        let r = rot.transpose();
        let t = -(r * Vec3::from(self.world_from_cam.translation));
        let k = Mat3::from_cols(
            Vec3::new(self.fx, 0.0, 0.0),
            Vec3::new(0.0, self.fy, 0.0),
            Vec3::new(self.cx, self.cy, 1.0),
        );
        (k, r, t)
    }

    /// Symmetric camera at `eye` looking at `target`, vertical field of view in degrees.
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        vfov_deg: f32,
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        check_res(width, height)?;
        if !(1.0..=170.0).contains(&vfov_deg) {
            return Err(CameraError::Bound { field: "vfov", bound: "in 1..=170 degrees", value: vfov_deg.to_string() });
        }
        let back = (eye - target).normalize();
        let right = up.cross(back).normalize_or(Vec3::X);
        let upv = back.cross(right);
        let rot = Quat::from_mat3(&Mat3::from_cols(right, upv, back));
        let tu = (vfov_deg.to_radians() * 0.5).tan();
        let tr = tu * width as f32 / height as f32;
        Camera::from_openxr(
            eye,
            rot,
            Fov { left: -tr.atan(), right: tr.atan(), up: tu.atan(), down: -tu.atan() },
            width,
            height,
        )
    }

    pub fn position(&self) -> Vec3A {
        self.world_from_cam.translation
    }

    /// World-space ray through continuous pixel coordinates (u, v): origin and unit direction.
    #[inline]
    pub fn ray(&self, u: f32, v: f32) -> (Vec3A, Vec3A) {
        let d = Vec3A::new((u - self.cx) / self.fx, -(v - self.cy) / self.fy, -1.0);
        (self.world_from_cam.translation, self.world_from_cam.matrix3.mul_vec3a(d).normalize())
    }

    /// Camera-space depth (distance along the view axis) of a world point.
    pub fn view_depth(&self, p: Vec3A) -> f32 {
        let fwd = -self.world_from_cam.matrix3.z_axis;
        (p - self.world_from_cam.translation).dot(fwd)
    }

    /// Whether any part of the world box [lo, hi] may be seen: false only when all eight
    /// corners lie beyond one plane of the view frustum (the image's four edges, widened by a
    /// pixel, and the camera's own plane). Conservative: a box that is seen is never refused.
    pub fn sees_box(&self, lo: Vec3A, hi: Vec3A) -> bool {
        let inv = self.world_from_cam.inverse();
        let (w, h) = (self.width as f32 + 1.0, self.height as f32 + 1.0);
        let (cx, cy) = (self.cx + 1.0, self.cy + 1.0);
        // Each plane as a·(x, y, z') ≥ 0 inside, with z' = −z the depth in front.
        let planes = [
            Vec3A::new(self.fx, 0.0, cx),
            Vec3A::new(-self.fx, 0.0, w - cx + 1.0),
            Vec3A::new(0.0, -self.fy, cy),
            Vec3A::new(0.0, self.fy, h - cy + 1.0),
            Vec3A::new(0.0, 0.0, 1.0),
        ];
        let mut corners = [Vec3A::ZERO; 8];
        for (k, c) in corners.iter_mut().enumerate() {
            let p = Vec3A::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let q = inv.transform_point3a(p);
            *c = Vec3A::new(q.x, q.y, -q.z);
        }
        planes.iter().all(|a| corners.iter().any(|c| a.dot(*c) >= 0.0))
    }

    /// Pixel coordinates and view depth of a world point, if in front of the camera.
    pub fn project(&self, p: Vec3A) -> Option<(f32, f32, f32)> {
        let c = self.world_from_cam.inverse().transform_point3a(p);
        if c.z >= -1e-6 {
            return None;
        }
        let z = -c.z;
        Some((self.cx + self.fx * c.x / z, self.cy - self.fy * c.y / z, z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn openxr_asymmetric_fov_maps_edges() {
        let fov = Fov { left: -0.9, right: 0.6, up: 0.7, down: -0.8 };
        let c = Camera::from_openxr(Vec3::new(0.1, 1.5, 0.3), Quat::from_rotation_y(0.4), fov, 200, 100).unwrap();
        let cam_dir = |u: f32, v: f32| c.world_from_cam.matrix3.inverse().mul_vec3a(c.ray(u, v).1);
        let l = cam_dir(0.0, 50.0);
        assert!(((l.x / -l.z) - fov.left.tan()).abs() < 1e-4);
        let r = cam_dir(200.0, 50.0);
        assert!(((r.x / -r.z) - fov.right.tan()).abs() < 1e-4);
        let u = cam_dir(100.0, 0.0);
        assert!(((u.y / -u.z) - fov.up.tan()).abs() < 1e-4);
        let p = c.position() + c.ray(37.0, 81.0).1 * 2.0;
        let (x, y, _) = c.project(p).unwrap();
        assert!((x - 37.0).abs() < 1e-3 && (y - 81.0).abs() < 1e-3);
    }

    #[test]
    fn opencv_round_trip_and_projection() {
        let k = Mat3::from_cols(Vec3::new(500.0, 0.0, 0.0), Vec3::new(0.0, 480.0, 0.0), Vec3::new(130.0, 120.0, 1.0));
        let r = Mat3::from_quat(Quat::from_euler(glam::EulerRot::XYZ, 0.2, -0.5, 0.1));
        let t = Vec3::new(0.05, -0.1, 0.6);
        let c = Camera::from_opencv(k, r, t, 256, 256).unwrap();
        let xw = Vec3::new(0.02, 0.03, -0.01);
        let xc = r * xw + t;
        let (u, v) = (500.0 * xc.x / xc.z + 130.0, 480.0 * xc.y / xc.z + 120.0);
        let (pu, pv, d) = c.project(xw.into()).unwrap();
        assert!((pu - u).abs() < 1e-2 && (pv - v).abs() < 1e-2, "{pu} {pv} vs {u} {v}");
        assert!((d - xc.z).abs() < 1e-4);
        let (k2, r2, t2) = c.to_opencv();
        assert!(
            (k2.z_axis - k.z_axis).length() < 1e-4
                && (r2.x_axis - r.x_axis).length() < 1e-4
                && (t2 - t).length() < 1e-4
        );
    }

    #[test]
    fn bad_cameras_are_refused() {
        let fov = Fov { left: -0.5, right: 0.5, up: 0.5, down: -0.5 };
        let e = Camera::from_openxr(Vec3::ZERO, Quat::IDENTITY, fov, 0, 10).unwrap_err();
        assert!(e.to_string().contains("`width` must be in 1..=8192, got 0"), "{e}");
        assert!(Camera::from_openxr(Vec3::ZERO, Quat::IDENTITY, Fov { right: -0.6, ..fov }, 10, 10).is_err());
        assert!(Camera::from_openxr(Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), fov, 10, 10).is_err());
        assert!(Camera::from_openxr(Vec3::ZERO, Quat::IDENTITY, Fov { up: f32::NAN, ..fov }, 10, 10).is_err());
    }
}
