//! Mixture of volumetric primitives: opacity volumes derived from the fine geometry, and a
//! front-to-back ray marcher over the posed primitives.

pub mod march;
pub mod volumes;
