//! Physics-inspired light features (paper Sec. 4.2): visibility over the light-grid
//! directions, visibility-aware diffuse (Eq. 8) and normalised Phong specular (Eq. 9) per
//! vertex of the coarse mesh, projected to texel-aligned UV maps.

pub mod projection;
pub mod shading;
pub mod visibility;

/// Per-vertex feature channels: diffuse RGB, then specular RGB for α = 16, 32, 64.
pub const CHANNELS: usize = 12;
/// Phong shininess of the three specular lobes.
pub const SHININESS: [f32; 3] = [16.0, 32.0, 64.0];
