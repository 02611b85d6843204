//! The trained lite-tier networks of the embedded default subject, built into the binary so
//! that everything runs with no files. `relit train teacher` and `relit train student` on
//! the default capture reproduce them (README, "Networks").

use super::student::{Student, StudentModel, Variant};
use super::teacher::Teacher;
use super::weights;
use crate::render::Prepared;
use crate::subject::{Subject, Tier};
use std::sync::{Arc, OnceLock};

pub const TEACHER: &[u8] = include_bytes!("../../models/default/lite/teacher.safetensors");
pub const STUDENT: &[u8] = include_bytes!("../../models/default/lite/student.safetensors");

/// Whether `prepared` is the default subject at the lite tier (what the weights were trained for).
pub fn applies(prepared: &Prepared) -> bool {
    applies_to(&prepared.subject, prepared.spec.tier)
}

/// [`applies`] before preparing: the default subject's content at the lite tier.
pub fn applies_to(subject: &Subject, tier: Tier) -> bool {
    static DEFAULT: OnceLock<String> = OnceLock::new();
    tier == Tier::Lite && subject.content_hash() == *DEFAULT.get_or_init(|| Subject::default_subject().content_hash())
}

/// The shipped teacher, for the default subject at the lite tier.
pub fn teacher(prepared: &Prepared) -> Option<Teacher> {
    if !applies(prepared) {
        return None;
    }
    let dev = burn::tensor::Device::default();
    let (spec, net) = weights::from_bytes(TEACHER, "shipped teacher", &dev).expect("the shipped teacher loads");
    Some(Teacher::new(spec, net, dev))
}

/// The shipped student as the renderer's colour stage, for the default subject at lite
/// (loaded once per process and shared by every renderer and session).
pub fn student(prepared: &Prepared) -> Option<Arc<StudentModel>> {
    static MODEL: OnceLock<Arc<StudentModel>> = OnceLock::new();
    if !applies(prepared) {
        return None;
    }
    Some(
        MODEL
            .get_or_init(|| {
                let dev = burn::tensor::Device::default();
                let (spec, net) =
                    weights::from_bytes(STUDENT, "shipped student", &dev).expect("the shipped student loads");
                let s = Student { variant: Variant::Ours, spec, net, dev };
                Arc::new(StudentModel::new(s, prepared).expect("the shipped student fits the lite tier"))
            })
            .clone(),
    )
}
