//! Shared helpers for the hopdem verification tests.
