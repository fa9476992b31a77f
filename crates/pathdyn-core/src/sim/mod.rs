//! Forward simulation of the robot under given torques, for verification.
