//! The shipped flatland scenes the studies read, built into the binary so
//! that the notebook does not depend on the working directory.

/// `flatland_scenes/parallel.json`: the two parallel segments of Fig 5.
pub const PARALLEL_JSON: &str = include_str!("../../flatland_scenes/parallel.json");

/// `flatland_scenes/room.json`: the closed room.
pub const ROOM_JSON: &str = include_str!("../../flatland_scenes/room.json");
