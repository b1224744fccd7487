//! The one error type of the core. `name` is the Python keyword, so messages read the same on
//! either side of the boundary.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("{name} = {value} is out of range: {expected}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: String,
    },
    #[error(
        "nu = {nu} cannot be placed: {n_disks} disks of diameter 1 do not fit in a {box_length} x \
         {box_length} cell (the initializer reaches nu = {max:.4} here; use a larger L or a smaller nu)"
    )]
    Overpacked {
        nu: f64,
        n_disks: usize,
        box_length: f64,
        max: f64,
    },
    /// A combination of effects that a strategy does not have, with the reason and the
    /// alternative.
    #[error("{name}: {reason}")]
    Unsupported { name: &'static str, reason: String },
    /// A scene that cannot advance (time stands still), with the cause and the alternative.
    #[error("{0}")]
    Stalled(String),
    #[error("non-finite position or velocity for disk {disk} at step {step}")]
    NonFinite { step: u64, disk: usize },
    #[error("checkpoint cannot be read: {0}")]
    Checkpoint(String),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Check `lo <= value <= hi` (and finiteness), naming the parameter on failure.
pub fn check_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &str,
) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: expected.to_string(),
        })
    }
}
