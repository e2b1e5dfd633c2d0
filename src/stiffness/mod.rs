//! Time-varying mesh stiffness of a spur-gear pair by the potential-energy method.
pub mod crack;
pub mod draws;
pub mod faults;
pub mod fillet;
pub mod geometry;
pub mod iso1328;
pub mod iso6336;
pub mod mesh;
pub mod quadrature;
pub mod separation;
pub mod random;
pub mod span;
pub mod transmission;
pub mod tooth;
