//! Errors the caller must fix.

/// Input the user must fix (the command line reports it with exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

/// Shorthand for a bad-input error.
pub fn bad_input(message: impl Into<String>) -> anyhow::Error {
    BadInput(message.into()).into()
}

/// Whether `err` (or any error it wraps) is input the user must fix: a [`BadInput`] or a
/// refused output folder.
pub fn is_bad_input(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<BadInput>().is_some()
            || e.downcast_ref::<ridechaos_io::IoError>()
                .is_some_and(ridechaos_io::IoError::is_refusal)
    })
}
