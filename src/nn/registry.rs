//! Which trained student colours a (subject, tier), loaded once per process: the one place
//! the CLI, the gRPC sessions (`OpenSession.model`), the GPU batches and the benches choose a
//! colour model.
//!
//! Weights come from, in order:
//! - a file the caller names (`relit render --weights FILE`);
//! - `DIR/models/TIER/student.safetensors` beside a subject loaded from `DIR` (what
//!   `relit train student --subject DIR --out DIR/models/lite` writes), registered with
//!   [`Registry::add_subject_dir`];
//! - the shipped student, built into the binary, for the default subject at lite.
//!
//! Each is parsed and rebuilt as the fast decoder once, keyed by (subject content hash, tier,
//! source), and shared by every renderer and session after that.

#[cfg(feature = "render")]
use super::infer::FastStudentModel;
#[cfg(feature = "render")]
use super::net::NetKind;
#[cfg(feature = "render")]
use super::student::{Student, Variant};
#[cfg(feature = "render")]
use crate::frame::Prepared;
#[cfg(feature = "render")]
use crate::subject::Tier;
#[cfg(feature = "render")]
use std::collections::HashMap;
#[cfg(feature = "render")]
use std::path::Path;
use std::path::PathBuf;
#[cfg(feature = "render")]
use std::sync::{Arc, Mutex, OnceLock};

/// What a render asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Choice {
    /// Trained weights where some apply to the subject and tier, physics colour otherwise.
    Auto,
    /// Physics-only colour (no network).
    Physics,
    /// A trained student; refused where none applies.
    Student,
    /// Student weights from this file.
    File(PathBuf),
}

impl Choice {
    /// `auto` (or empty), `physics` or `student`.
    pub fn parse(s: &str) -> Result<Choice, ModelError> {
        match s {
            "" | "auto" => Ok(Choice::Auto),
            "physics" => Ok(Choice::Physics),
            "student" => Ok(Choice::Student),
            _ => Err(ModelError::Unknown { value: s.into() }),
        }
    }
}

#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ModelError {
    #[error("`model` must be auto, physics or student, got {value:?}")]
    Unknown { value: String },
    #[error(
        "no trained student for subject {subject:?} at the {tier} tier: train one into \
         SUBJECT_DIR/models/{tier}/ (relit train student), or use model auto or physics"
    )]
    NoStudent { subject: String, tier: &'static str },
    #[error("student weights {path}: {msg}")]
    Load { path: String, msg: String },
}

impl ModelError {
    /// A stable name for metrics and logs.
    pub fn kind(&self) -> &'static str {
        match self {
            ModelError::Unknown { .. } => "invalid_argument",
            ModelError::NoStudent { .. } => "failed_precondition",
            ModelError::Load { .. } => "internal",
        }
    }
}

#[cfg(feature = "render")]
type Key = (String, Tier, String);

#[cfg(feature = "render")]
#[derive(Default)]
pub struct Registry {
    /// Subject content hash → the folder it was loaded from.
    dirs: Mutex<HashMap<String, PathBuf>>,
    loaded: Mutex<HashMap<Key, Arc<FastStudentModel>>>,
}

#[cfg(feature = "render")]
impl Registry {
    /// The process's registry.
    pub fn global() -> &'static Registry {
        static R: OnceLock<Registry> = OnceLock::new();
        R.get_or_init(Registry::default)
    }

    /// Remember where a subject (by content hash) was loaded from, so that weights stored
    /// beside it serve it.
    pub fn add_subject_dir(&self, subject_hash: &str, dir: &Path) {
        self.dirs.lock().expect("lock").insert(subject_hash.into(), dir.into());
    }

    /// The weights file stored beside `prepared`'s subject for its tier, if there is one.
    pub fn beside(&self, prepared: &Prepared) -> Option<PathBuf> {
        let dir = self.dirs.lock().expect("lock").get(&prepared.subject_hash).cloned()?;
        let p = dir.join("models").join(prepared.spec.tier.name()).join("student.safetensors");
        p.is_file().then_some(p)
    }

    /// The colour model for `choice` (None: physics colour).
    pub fn colour(&self, prepared: &Prepared, choice: &Choice) -> Result<Option<Arc<FastStudentModel>>, ModelError> {
        match choice {
            Choice::Physics => Ok(None),
            Choice::File(p) => self.load_file(prepared, p).map(Some),
            Choice::Auto => self.trained(prepared),
            Choice::Student => self.trained(prepared)?.map(Some).ok_or_else(|| ModelError::NoStudent {
                subject: prepared.subject.name.clone(),
                tier: prepared.spec.tier.name(),
            }),
        }
    }

    /// The trained student that applies to `prepared`: stored beside its subject, else the
    /// shipped one.
    pub fn trained(&self, prepared: &Prepared) -> Result<Option<Arc<FastStudentModel>>, ModelError> {
        if let Some(p) = self.beside(prepared) {
            return self.load_file(prepared, &p).map(Some);
        }
        Ok(super::shipped::student(prepared))
    }

    fn load_file(&self, prepared: &Prepared, path: &Path) -> Result<Arc<FastStudentModel>, ModelError> {
        let key = (prepared.subject_hash.clone(), prepared.spec.tier, path.display().to_string());
        if let Some(m) = self.loaded.lock().expect("lock").get(&key) {
            return Ok(m.clone());
        }
        let err = |msg: String| ModelError::Load { path: path.display().to_string(), msg };
        let dev = burn::tensor::Device::default();
        let (spec, net) = super::weights::load(path, &dev).map_err(|e| err(e.to_string()))?;
        let variant = match spec.kind {
            NetKind::Student if spec.in_ch == 3 => Variant::NoSpec,
            NetKind::Student => Variant::Ours,
            k => return Err(err(format!("a {k:?} network cannot colour frames; give student weights"))),
        };
        let s = Student { variant, spec, net, dev };
        let m = Arc::new(FastStudentModel::new(&s, prepared).map_err(|e| err(e.to_string()))?);
        // Two callers racing here build the same model; the first one stored is kept.
        Ok(self.loaded.lock().expect("lock").entry(key).or_insert(m).clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subject::Subject;

    #[test]
    fn choices_resolve_once_and_refuse_what_does_not_apply() {
        assert_eq!(Choice::parse("").unwrap(), Choice::Auto);
        let e = Choice::parse("best").unwrap_err();
        assert!(e.to_string().contains("auto, physics or student") && e.to_string().contains("best"), "{e}");
        assert_eq!(e.kind(), "invalid_argument");
        let r = Registry::default();
        let lite = Prepared::new(Arc::new(Subject::default_subject()), Tier::Lite);
        // The default subject at lite: the shipped student, the same instance every time.
        let a = r.colour(&lite, &Choice::Auto).unwrap().expect("shipped");
        let b = r.colour(&lite, &Choice::Student).unwrap().expect("shipped");
        assert!(Arc::ptr_eq(&a, &b));
        assert!(r.colour(&lite, &Choice::Physics).unwrap().is_none());
        // The tiny tier has no weights: auto is physics, student is refused, naming the tier.
        let tiny = Prepared::new(Arc::new(Subject::default_subject()), Tier::Tiny);
        assert!(r.colour(&tiny, &Choice::Auto).unwrap().is_none());
        let e = r.colour(&tiny, &Choice::Student).err().expect("refused");
        assert!(e.to_string().contains("tiny") && e.kind() == "failed_precondition", "{e}");
        // Weights stored beside a subject folder serve that subject, loaded once.
        let dir = std::env::temp_dir().join(format!("relit-registry-{}", std::process::id()));
        let models = dir.join("models").join("lite");
        std::fs::create_dir_all(&models).unwrap();
        std::fs::write(models.join("student.safetensors"), super::super::shipped::STUDENT).unwrap();
        r.add_subject_dir(&lite.subject_hash, &dir);
        let c = r.colour(&lite, &Choice::Auto).unwrap().expect("beside the subject");
        assert!(!Arc::ptr_eq(&a, &c), "the file's weights, not the shipped instance");
        assert!(Arc::ptr_eq(&c, &r.colour(&lite, &Choice::Student).unwrap().unwrap()));
        // A file that is not a student is refused with its path.
        let bad = dir.join("teacher.safetensors");
        std::fs::write(&bad, super::super::shipped::TEACHER).unwrap();
        let e = r.colour(&lite, &Choice::File(bad.clone())).err().expect("refused");
        assert!(e.to_string().contains(&bad.display().to_string()) && e.kind() == "internal", "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
