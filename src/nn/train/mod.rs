//! Training: the teacher from a light-stage capture through the linear march, the students
//! from teacher renders (or path-traced images) under training envmaps. Seeded (each step
//! draws from `seed ^ step`), resumable (a checkpoint holds the weights, the step and Adam's
//! moments, so a resumed run equals an uninterrupted one), with a progress bar, a loss CSV and
//! a loss PNG beside the weights.
//!
//! The rooms: `run` (options, checkpoints, schedule), `loss` (the image loss and its spaces),
//! `teacher` (the teacher's training), `data` (the students' dataset and its cache) and
//! `student` (the students' training).

mod data;
mod loss;
mod run;
mod student;
mod teacher;

pub use data::*;
pub use loss::*;
pub use run::*;
pub use student::*;
pub use teacher::*;
