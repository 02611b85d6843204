//! The one table of how the service refuses or fails a request: every kind's gRPC code, the
//! code's name on the wire (`FrameError.code` in a reply) and the label its metrics count it
//! under. Handlers build their errors as `Refusal::KIND.status(message)` and label their
//! counters with `kind.label()`; domain errors name their kind through the `From` impls here
//! (an envmap too large to decode, a model the server lacks, a frame's device failure). No
//! other code in `server/` builds a `tonic::Status` (a test reads the sources).

use tonic::{Code, Status};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Refusal {
    /// A field out of bounds, missing or malformed: the message names the field, the bound
    /// and the value given.
    InvalidArgument,
    /// A job, subject, hand or session that is not there.
    NotFound,
    /// Asked before it can be: a job's result before the job is done, a trained student the
    /// server does not have.
    FailedPrecondition,
    /// The worker pool cannot carry another session at the rate it asks (admission).
    Capacity,
    /// One client address holds its most sessions (`--max-sessions-per-client`).
    PerClient,
    /// The server holds its most sessions (`--max-sessions`).
    MaxSessions,
    /// A session whose replies could exceed the reply limit (`--max-reply-mib`).
    ReplySize,
    /// The frame queue is full: the frame is dropped.
    QueueFull,
    /// Every envmap decode turn is taken (`--max-decodes`).
    DecodeBusy,
    /// A client's upload decode rate is spent (`--upload-texels-per-s`).
    UploadRate,
    /// An upload whose decode would exceed the memory budget (`--decode-budget-mib`).
    DecodeBudget,
    /// The job store holds its most jobs (`--max-jobs`).
    JobsFull,
    /// A session that sent no frame, or read no reply, within its deadline.
    Idle,
    /// The server is stopping, or the thread or worker a request needs is gone: retry.
    Unavailable,
    /// A missing or wrong bearer token.
    Unauthenticated,
    /// A method the server does not have.
    Unimplemented,
    /// The device that ran a frame failed.
    Device,
    /// The worker lost a frame (its batch panicked).
    Worker,
    /// The server's own failure (a store that could not write, a task that stopped).
    Internal,
}

impl Refusal {
    /// Every kind, for tests and documentation.
    pub const ALL: [Refusal; 19] = [
        Refusal::InvalidArgument,
        Refusal::NotFound,
        Refusal::FailedPrecondition,
        Refusal::Capacity,
        Refusal::PerClient,
        Refusal::MaxSessions,
        Refusal::ReplySize,
        Refusal::QueueFull,
        Refusal::DecodeBusy,
        Refusal::UploadRate,
        Refusal::DecodeBudget,
        Refusal::JobsFull,
        Refusal::Idle,
        Refusal::Unavailable,
        Refusal::Unauthenticated,
        Refusal::Unimplemented,
        Refusal::Device,
        Refusal::Worker,
        Refusal::Internal,
    ];

    /// The table: gRPC code and metric label.
    const fn entry(self) -> (Code, &'static str) {
        match self {
            Refusal::InvalidArgument => (Code::InvalidArgument, "invalid_argument"),
            Refusal::NotFound => (Code::NotFound, "not_found"),
            Refusal::FailedPrecondition => (Code::FailedPrecondition, "failed_precondition"),
            Refusal::Capacity => (Code::ResourceExhausted, "capacity"),
            Refusal::PerClient => (Code::ResourceExhausted, "per_client"),
            Refusal::MaxSessions => (Code::ResourceExhausted, "max_sessions"),
            Refusal::ReplySize => (Code::ResourceExhausted, "reply_size"),
            Refusal::QueueFull => (Code::ResourceExhausted, "queue_full"),
            Refusal::DecodeBusy => (Code::ResourceExhausted, "busy"),
            Refusal::UploadRate => (Code::ResourceExhausted, "rate"),
            Refusal::DecodeBudget => (Code::ResourceExhausted, "budget"),
            Refusal::JobsFull => (Code::ResourceExhausted, "jobs_full"),
            Refusal::Idle => (Code::DeadlineExceeded, "idle"),
            Refusal::Unavailable => (Code::Unavailable, "unavailable"),
            Refusal::Unauthenticated => (Code::Unauthenticated, "unauthenticated"),
            Refusal::Unimplemented => (Code::Unimplemented, "unimplemented"),
            Refusal::Device => (Code::Internal, "device"),
            Refusal::Worker => (Code::Internal, "worker"),
            Refusal::Internal => (Code::Internal, "internal"),
        }
    }

    pub const fn code(self) -> Code {
        self.entry().0
    }

    /// The metric label (snake_case, stable).
    pub const fn label(self) -> &'static str {
        self.entry().1
    }

    /// The code's name as the wire spells it in a reply's `FrameError.code`.
    pub const fn code_name(self) -> &'static str {
        match self.code() {
            Code::InvalidArgument => "INVALID_ARGUMENT",
            Code::NotFound => "NOT_FOUND",
            Code::FailedPrecondition => "FAILED_PRECONDITION",
            Code::ResourceExhausted => "RESOURCE_EXHAUSTED",
            Code::DeadlineExceeded => "DEADLINE_EXCEEDED",
            Code::Unavailable => "UNAVAILABLE",
            Code::Unauthenticated => "UNAUTHENTICATED",
            Code::Unimplemented => "UNIMPLEMENTED",
            _ => "INTERNAL",
        }
    }

    /// The status a client gets: this kind's code and `message`.
    pub fn status(self, message: impl Into<String>) -> Status {
        Status::new(self.code(), message)
    }
}

/// An envmap that cannot be decoded within the memory budget is the server's limit; any
/// other decode failure is the upload's fault.
impl From<&crate::envmap::EnvmapError> for Refusal {
    fn from(e: &crate::envmap::EnvmapError) -> Refusal {
        if e.kind() == "budget" {
            Refusal::DecodeBudget
        } else {
            Refusal::InvalidArgument
        }
    }
}

/// A model the client names wrongly, one the server was not trained for, or weights that do
/// not load (the server's failure: its path is logged, not told).
impl From<&crate::nn::registry::ModelError> for Refusal {
    fn from(e: &crate::nn::registry::ModelError) -> Refusal {
        use crate::nn::registry::ModelError;
        match e {
            ModelError::Unknown { .. } => Refusal::InvalidArgument,
            ModelError::NoStudent { .. } => Refusal::FailedPrecondition,
            ModelError::Load { .. } => Refusal::Internal,
        }
    }
}

impl From<&super::validate::FrameError> for Refusal {
    fn from(e: &super::validate::FrameError) -> Refusal {
        use super::validate::FrameError;
        match e {
            FrameError::Invalid(_) => Refusal::InvalidArgument,
            FrameError::Device(_) => Refusal::Device,
            FrameError::Worker(_) => Refusal::Worker,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    /// Labels are distinct snake_case, every kind is listed, and each code name is the one
    /// tonic's code stands for.
    #[test]
    fn every_kind_has_one_code_and_its_own_label() {
        let labels: HashSet<&str> = Refusal::ALL.iter().map(|r| r.label()).collect();
        assert_eq!(labels.len(), Refusal::ALL.len(), "two kinds share a label");
        for r in Refusal::ALL {
            assert!(r.label().chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{r:?}");
            let want = format!("{:?}", r.code());
            let camel: String = r.code_name().split('_').map(|w| w[..1].to_string() + &w[1..].to_lowercase()).collect();
            assert_eq!(camel, want, "{r:?}");
            assert_eq!(r.status("m").code(), r.code());
        }
    }

    /// No code in `server/` outside this table builds a status of its own (tests aside): a
    /// new refusal gets a kind here, with its code and label.
    #[test]
    fn no_status_is_built_outside_the_table() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/server");
        let mut found = Vec::new();
        for entry in std::fs::read_dir(&dir).expect("src/server") {
            let path = entry.expect("an entry").path();
            if path.extension().is_none_or(|e| e != "rs") || path.ends_with("refusal.rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("a source file");
            let body = text.split("#[cfg(test)]").next().unwrap_or("");
            for (n, line) in body.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                let ctor = code.find("Status::").map(|i| &code[i + 8..]).and_then(|r| r.chars().next());
                if ctor.is_some_and(|c| c.is_ascii_lowercase()) {
                    found.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
                }
            }
        }
        assert!(found.is_empty(), "statuses built outside server::refusal:\n{}", found.join("\n"));
    }
}
