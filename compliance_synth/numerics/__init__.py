"""Numerics: the portable algebra every other part computes with -- 3×3 products, Cholesky,
substitutions, inverses and small least squares over stacks (:mod:`.linalg3`), the Jacobi
eigen-decomposition and SVD (:mod:`.jacobi`), compensated sums and products (:mod:`.compensated`).
No BLAS or LAPACK: the same bits on every CPU.  Imports nothing else of csynth but its errors and
tolerances."""
