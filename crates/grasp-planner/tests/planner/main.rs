//! Integration tests of grasp-planner (one binary, one module per topic).

mod fixed_palm;
mod global;
mod idle_fingers;
mod joint_moves;
mod local;
mod reach;
mod surfaces;
mod trajectory;
