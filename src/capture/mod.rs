//! The synthetic light stage: a physically based reference renderer, the rig (a dome of point
//! lights and a ring of calibrated cameras), pose sequences and the capture dataset format.

pub mod format;
pub mod reference;
pub mod rig;
pub mod sequence;
pub mod synth;
