//! The soilbag command-line tool.

fn main() {}
