//! The model's integration tests, one program: each module is a group of checks, and the
//! generic integration loops they instantiate are compiled once for all of them.

mod chain;
mod common;
mod ensemble;
mod instruction_sets;
mod periodic;
mod roads;
mod vehicle;
