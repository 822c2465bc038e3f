//! Limits of the numerical methods the core shares (a leaf: the parameters' validation, the
//! geometry's conditioning check and the modes all use it).

/// Bound on the iterations of the core's eigenvalue and singular value decompositions: far
/// above what a 6×6 or 12×12 matrix needs (tens), so that it only ever stops a decomposition
/// that would not converge (nalgebra's default is unbounded).
pub const MAX_ITERATIONS: usize = 10_000;
