//! Integration tests of grasp-planner (one binary, one module per topic).

mod global;
mod local;
mod surfaces;
mod trajectory;
