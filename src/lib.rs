//! splashdown: placeholder
pub use sph_core as core;
