//! Serial chains from URDF files. (API fixed; implementation in progress.)

use super::Chain;
use std::path::Path;

/// Why a URDF could not become a chain. The message names the file, the
/// element and the reason.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {element}: {reason}")]
pub struct UrdfError {
    /// The file (or the source name given for a string).
    pub file: String,
    /// The element: `link "name"`, `joint "name"`, `robot`, ...
    pub element: String,
    /// What is wrong.
    pub reason: String,
}

/// The chain from `base` (default: the root link) to `tip` (default: the only
/// leaf) of the URDF text `xml`; `source` names it in errors.
pub fn chain_from_urdf_str(xml: &str, source: &str, base: Option<&str>, tip: Option<&str>) -> Result<Chain, UrdfError> {
    let _ = (xml, source, base, tip);
    todo!("chain_from_urdf_str")
}

/// [`chain_from_urdf_str`] on a file.
pub fn load_chain(path: &Path, base: Option<&str>, tip: Option<&str>) -> Result<Chain, UrdfError> {
    let _ = (path, base, tip);
    todo!("load_chain")
}
