//! The one matrix product of the fast inference path, over the `gemm` crate (the kernels
//! burn's flex backend runs, SIMD-dispatched natively and WebAssembly SIMD in the browser),
//! behind a safe signature.

/// `c = a · b` for row-major `a` `[m, k]`, `b` `[k, n]` and `c` `[m, n]` (its first `m · n`
/// values), on the calling thread.
///
/// # Panics
/// When a slice is shorter than its matrix.
// gemm's API is raw pointers and strides (BLAS style): an unsafe call with its bounds checked
// first (the workspace's others: the CLI's allocator tuning and the ratio benchmark's sgemm).
#[allow(unsafe_code)]
pub fn product(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    assert!(
        a.len() >= m * k && b.len() >= k * n && c.len() >= m * n,
        "product: slices of {}, {} and {} values for [{m}, {k}] · [{k}, {n}]",
        a.len(),
        b.len(),
        c.len()
    );
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        c[..m * n].fill(0.0);
        return;
    }
    // SAFETY: `a`, `b` and `c` hold the m × k, k × n and m × n row-major matrices that the
    // strides describe (checked above: column stride 1, row stride the width), `c` is a
    // mutable borrow and so aliases neither input, and f32 is one of gemm's scalar types.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            false,
            a.as_ptr(),
            1,
            k as isize,
            b.as_ptr(),
            1,
            n as isize,
            1.0f32,
            1.0f32,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::product;

    #[test]
    fn it_multiplies_row_major_matrices_over_what_was_there() {
        // [2, 3] · [3, 2], written over sevens (one more value than the product, kept).
        let a = [1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b = [1.0f32, 0.5, -1.0, 2.0, 0.0, 1.0];
        let mut c = [7.0f32; 5];
        product(2, 3, 2, &a, &b, &mut c);
        assert_eq!(c, [-1.0, 7.5, -1.0, 18.0, 7.0]);
    }

    #[test]
    fn an_empty_inner_dimension_gives_zeros() {
        let mut c = [7.0f32; 2];
        product(2, 0, 1, &[], &[], &mut c);
        assert_eq!(c, [0.0, 0.0]);
    }
}
