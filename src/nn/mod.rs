//! Networks (Section 4 of the paper): the OLAT teacher, the student, the DRAM-style bottleneck
//! baseline, their inputs, weights, training and evaluation. See [`net`] for the architecture.

pub mod eval;
pub mod frame;
pub mod infer;
pub mod inputs;
pub mod net;
pub mod plot;
pub mod registry;
pub mod shipped;
pub mod student;
pub mod teacher;
pub mod train;
pub mod weights;
