//! Placeholder: the step benchmark is added below.
fn main() {}
