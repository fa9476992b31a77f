//! Paths: joint-space splines and Cartesian curves parameterised by arc length.
