//! sim-core (under construction)
