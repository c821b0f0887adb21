//! Plotting helpers: placeholder until the module lands.
