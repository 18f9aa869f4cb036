//! A trajectory from one or more files of any format swirl reads, chosen by the file name.

use crate::error::{ConfigError, err};
use crate::{Frame, gsd, samos, xyz};

/// The frames of a trajectory in one or more files, in the order given: a `.gsd` file
/// ([`gsd::read_gsd`], every frame, `Time` from swirl's log or else absent), an
/// extended-XYZ file (`.xyz`, `.extxyz`: every frame), or SAMoS text frames (any other name:
/// one frame per file, as SAMoS writes them). With `configuration/step` of GSD frames when every
/// file is GSD.
pub fn read_trajectory(
    paths: &[std::path::PathBuf],
) -> Result<(Vec<Frame>, Option<Vec<u64>>), ConfigError> {
    let (mut frames, mut steps) = (Vec::new(), Some(Vec::new()));
    for path in paths {
        let name = path.display().to_string();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match ext.to_ascii_lowercase().as_str() {
            "gsd" => {
                let (f, s) = gsd::read_gsd(path)
                    .map_err(|e| err(&name, 0, format!("frame {}: {}", e.frame, e.what)))?;
                frames.extend(f);
                if let Some(all) = steps.as_mut() {
                    all.extend(s);
                }
            }
            "xyz" | "extxyz" => {
                frames.extend(xyz::read_xyz_frames(path)?);
                steps = None;
            }
            _ => {
                let text =
                    std::fs::read_to_string(path).map_err(|e| err(&name, 0, e.to_string()))?;
                let f = samos::parse_samos_frame(&text, &name)?;
                if f.positions.is_empty() {
                    return Err(err(&name, 0, "no particles in the file"));
                }
                frames.push(f);
                steps = None;
            }
        }
    }
    Ok((frames, steps))
}
