//! optim (under construction)
