//! Conformance: the corpora a module is checked on ([`corpora`]) and the comparison of its
//! values with the reference ([`compare`]). `check`, `bench` and `paper` use them through
//! the kinds' run loops (`crate::kinds`); what is reported of the comparison is
//! [`crate::report`]'s.

pub mod compare;
pub mod corpora;

pub use compare::{Expected, Match, Mismatch, Tally, same, ulp_distance};
pub use corpora::{Corpora, DEFAULT_POINTS, DEFAULT_SEED, GPU_ASSISTED_POINTS, split_cell};
