//! Core errors become the exception classes of `granshear.errors`; a new variant does not
//! compile until it is mapped here.

use crate::error::Error;
use pyo3::import_exception;
use pyo3::PyErr;

import_exception!(granshear.errors, ParameterError);
import_exception!(granshear.errors, SimulationError);
import_exception!(granshear.errors, CheckpointError);

pub fn to_pyerr(err: Error) -> PyErr {
    let msg = err.to_string();
    match err {
        Error::InvalidParameter { .. } | Error::Overpacked { .. } | Error::Unsupported { .. } => {
            ParameterError::new_err(msg)
        }
        Error::NonFinite { .. } | Error::Stalled(_) => SimulationError::new_err(msg),
        Error::Checkpoint(_) => CheckpointError::new_err(msg),
    }
}
