//! The file formats of swirl: configurations and trajectories in and out. A [`Frame`] is what
//! every reader returns and every writer takes (lengths and times in the file's units). Text
//! readers ([`xyz`], [`samos`], [`config`]'s tables) reject bad input with a [`ConfigError`]
//! naming the file and the line; [`gsd`] and [`vtk`] name the file and the frame. Every file is
//! written through [`atomic::write`] (a temporary name, then a rename), so a killed process leaves
//! the old file or the new one. The modules depend only downwards: [`error`] and [`frame`] at the
//! bottom, then [`atomic`], the single formats, and [`trajectory`] (any of them by file name) on
//! top.
//!
//! ```
//! use swirl_geometry::Vec2;
//! use swirl_io::{Frame, xyz};
//! let frame = Frame {
//!     time: Some(2.5),
//!     domain: Some([10.0, 10.0]),
//!     species: vec!["C".into()],
//!     positions: vec![Vec2::new(1.0, 2.0)],
//!     ..Frame::default()
//! };
//! let mut text = String::new();
//! xyz::append_xyz_frame(&mut text, &frame);
//! assert_eq!(xyz::parse_xyz_frames(&text, "a.xyz")?, vec![frame]);
//! # Ok::<(), swirl_io::ConfigError>(())
//! ```

pub mod atomic;
pub mod config;
pub mod error;
pub mod frame;
pub mod gsd;
pub mod samos;
pub mod trajectory;
pub mod vtk;
pub mod xyz;

pub use error::ConfigError;
pub use frame::Frame;
