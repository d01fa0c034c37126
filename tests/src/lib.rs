//! Cross-crate regression suites of smokebench (in `tests/`): physics of the built-in scenes,
//! agreement of the ray-query paths, smoke-density sweeps and experiment contracts.
