//! Time-optimal motion along the path (eq. 23, §5).
