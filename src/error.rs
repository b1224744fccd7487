//! The one error type of the core. `name` is the Python keyword, so messages read the same on
//! either side of the boundary.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("{name} = {} is out of range: {expected}", Shown(*value))]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: String,
    },
    #[error(
        "nu = {nu} cannot be placed: {n_disks} disks{} do not fit in a {box_length} x \
         {box_length} cell (the initializer reaches nu = {max:.4} here; use a larger L or a smaller nu)",
        of_diameter(*largest)
    )]
    Overpacked {
        nu: f64,
        n_disks: usize,
        box_length: f64,
        max: f64,
        /// The largest diameter (1 for equal disks; the smallest is 1).
        largest: f64,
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

/// " of diameter 1" for equal disks, ", the largest of diameter D," for several sizes.
fn of_diameter(largest: f64) -> String {
    if largest == 1.0 {
        " of diameter 1".into()
    } else {
        format!(", the largest of diameter {largest},")
    }
}

/// A value as a message shows it: plain decimals, or an exponent where those would run long
/// (1e-300, not three hundred zeros).
struct Shown(f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-5..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_shown_short() {
        let shown = |v: f64| Shown(v).to_string();
        assert_eq!(shown(0.95), "0.95");
        assert_eq!(shown(1e-300), "1e-300");
        assert_eq!(shown(-2.5e20), "-2.5e20");
        assert_eq!(shown(1e9), "1000000000");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(0.0), "0");
    }
}
