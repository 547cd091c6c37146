//! The coupling's integration tests in one binary: momentum and load balance of the
//! fluid-body exchange (`coupling`), surface sampling of every shape (`sampling`).

mod coupling;
mod sampling;
