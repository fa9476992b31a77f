//! Inverse kinematics along a Cartesian path (§4.1 eqs. 29-31).
