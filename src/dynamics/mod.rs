//! The 8-DOF gear-pair model (motor; pinion x, y, theta; wheel x, y, theta; load) with
//! time-varying mesh stiffness and damping, a backlash dead zone and sliding friction
//! (docs/dynamics.md), and its simulation on the DOP853 integrator.
pub mod batch;
pub mod contact;
pub mod curve;
pub mod intervals;
pub mod modal;
pub mod model;
pub mod notes;
pub mod params;
pub mod record;
pub mod simulate;
pub mod speed;
pub mod start;
pub mod torque;
pub mod tvms;
