//! The built-in `office` scene (Fig 14), generated in code.
