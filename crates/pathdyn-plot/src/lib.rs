//! Pictures of pathdyn results (plotters, SVG and PNG). Depends on the core only.
