//! Examples and integration tests of blf live in this package.

// The README's Rust blocks run as doctests of this package, so they cannot
// drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
