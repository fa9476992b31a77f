//! Projection of the equations of motion onto the path coordinate (eqs. 10-12).
