//! Flatland (D = 1) world: placeholder until the module lands.
