//! Examples and integration tests of blf live in this package.
