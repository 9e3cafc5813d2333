//! experiment (under construction)
