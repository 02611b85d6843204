//! Physics-inspired light features (paper Sec. 4.2): visibility over the light-grid
//! directions, visibility-aware diffuse (Eq. 8) and normalised Phong specular (Eq. 9) per
//! vertex of the coarse mesh, projected to texel-aligned UV maps.

pub mod projection;
pub mod shading;
pub mod sharp;
pub mod visibility;

/// Per-vertex light channels: diffuse RGB, then specular RGB for α = 16, 32, 64.
pub const CHANNELS: usize = 12;
/// Per-vertex feature planes: the light channels, then [`VIEW_COS`].
pub const PLANES: usize = CHANNELS + 1;
/// The plane of the view cosine n·v (signed: negative where the vertex faces away). It is a
/// geometric quantity, not light: students read it as is, without dividing by the envmap's
/// energy. Phong lobes fixed by roughness cannot say how the skin's Fresnel and masking
/// change a highlight with the view; this plane lets a network learn that.
pub const VIEW_COS: usize = CHANNELS;
/// Phong shininess of the three specular lobes.
pub const SHININESS: [f32; 3] = [16.0, 32.0, 64.0];
