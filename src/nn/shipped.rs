//! The trained lite-tier networks of the embedded default subject, built into the binary so
//! that everything runs with no files. `relit train teacher` and `relit train student` on
//! the default capture reproduce them (README, "Networks").

#[cfg(feature = "render")]
use super::infer::FastStudentModel;
#[cfg(feature = "render")]
use super::student::{Student, Variant};
#[cfg(feature = "render")]
use super::teacher::Teacher;
#[cfg(feature = "render")]
use super::weights;
#[cfg(feature = "render")]
use crate::frame::Prepared;
use crate::subject::{Subject, Tier};
#[cfg(feature = "render")]
use std::sync::Arc;
use std::sync::OnceLock;

pub const TEACHER: &[u8] = include_bytes!("../../models/default/lite/teacher.safetensors");
pub const STUDENT: &[u8] = include_bytes!("../../models/default/lite/student.safetensors");

/// The default subject's content hash, computed once per process.
fn default_hash() -> &'static str {
    static DEFAULT: OnceLock<String> = OnceLock::new();
    DEFAULT.get_or_init(|| Subject::default_subject().content_hash())
}

#[cfg(feature = "render")]
/// Whether `prepared` is the default subject at the lite tier (what the weights were trained
/// for); cheap: both hashes are computed once.
pub fn applies(prepared: &Prepared) -> bool {
    prepared.spec.tier == Tier::Lite && prepared.subject_hash == default_hash()
}

/// [`applies`] before preparing: the default subject's content at the lite tier.
pub fn applies_to(subject: &Subject, tier: Tier) -> bool {
    tier == Tier::Lite && subject.content_hash() == default_hash()
}

#[cfg(feature = "render")]
/// The shipped teacher, for the default subject at the lite tier.
pub fn teacher(prepared: &Prepared) -> Option<Teacher> {
    if !applies(prepared) {
        return None;
    }
    let dev = burn::tensor::Device::default();
    let (spec, net) = weights::from_bytes(TEACHER, "shipped teacher", &dev).expect("the shipped teacher loads");
    Some(Teacher::new(spec, net, dev))
}

#[cfg(feature = "render")]
/// The shipped student's burn network (training, evaluation and the reference the fast
/// decoder is tested against), for the default subject at lite.
pub fn student_net(prepared: &Prepared) -> Option<Student> {
    if !applies(prepared) {
        return None;
    }
    let dev = burn::tensor::Device::default();
    let (spec, net) = weights::from_bytes(STUDENT, "shipped student", &dev).expect("the shipped student loads");
    Some(Student { variant: Variant::Ours, spec, net, dev })
}

#[cfg(feature = "render")]
/// The shipped student as the renderer's colour stage (the direct-convolution decoder of
/// `infer`), for the default subject at lite (built once per process and shared by every
/// renderer and session).
pub fn student(prepared: &Prepared) -> Option<Arc<FastStudentModel>> {
    static MODEL: OnceLock<Arc<FastStudentModel>> = OnceLock::new();
    if !applies(prepared) {
        return None;
    }
    // The weights are parsed once, on the first call; later calls (one per GPU batch, one
    // per session) only clone the handle.
    Some(
        MODEL
            .get_or_init(|| {
                let s = student_net(prepared).expect("applies");
                Arc::new(FastStudentModel::new(&s, prepared).expect("the shipped student fits the lite tier"))
            })
            .clone(),
    )
}
