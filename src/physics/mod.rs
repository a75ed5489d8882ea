//! Contact laws, forces, time integration, time step, neighbour search.

pub mod cell_grid;
pub mod contact_law;
pub mod forces;
pub mod integrator;
pub mod neighbours;
pub mod timestep;
