//! Straight-line solve of M(q) x = b by M = Lᵀ D L, specialised to the entries of M that are
//! zero for every q.
//!
//! The pivots run from the last coordinate to the first, the leaves of the tree first
//! (Featherstone's LTDL factorisation, *Rigid Body Dynamics Algorithms* §6.5): coordinates
//! are numbered parents before children, so this order creates no fill-in and the zeros
//! between the branches of a tree survive in L. The emitted code performs exactly the
//! operations of the runtime's `Ldlt::new` and `Ldlt::solve` on M with its rows and columns
//! reversed, in the same order, minus the products with an entry of L that is structurally
//! zero; its results are therefore those, bit for bit, and a matrix that is not positive
//! definite fails at the same pivot with the same value.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

// The longest sum of the solve has N − 1 products after its first term, N at most
// MAX_TREE_COORDINATES for a tree and MAX_DOF for a Lagrangian model: no chain of it needs the
// emitter's splitting.
const _: () = assert!(crate::limits::MAX_DOF <= super::MAX_CHAIN);
const _: () = assert!(crate::limits::MAX_TREE_COORDINATES <= super::MAX_CHAIN);

/// The emitted `solve_mass` and its operation count.
pub(super) struct Solve {
    /// The trait method.
    pub tokens: TokenStream,
    /// Arithmetic operations: every product, subtraction and division (the other functions
    /// count one per scheduled `let`, a sum of several terms as one).
    pub ops: usize,
}

/// Which entries of the factor can be nonzero, by elimination position (position p holds
/// coordinate n − 1 − p): `a(i, j)` says whether M_ij (coordinates, i ≠ j) is not zero for
/// every q; the result `nz[p][r]` (p > r) adds the fill-in of the factorisation,
/// nonzero when the entry of M is or when both positions couple to an earlier one.
pub(super) fn pattern(n: usize, a: impl Fn(usize, usize) -> bool) -> Vec<Vec<bool>> {
    let c = |p: usize| n - 1 - p;
    let mut nz = vec![vec![false; n]; n];
    for r in 0..n {
        for p in (r + 1)..n {
            nz[p][r] = a(c(p), c(r)) || (0..r).any(|k| nz[p][k] && nz[r][k]);
        }
    }
    nz
}

/// Emits `solve_mass` for an `n × n` M whose factor has the nonzero pattern `nz`
/// (from [`pattern`]). Names carry coordinate indices: `l{i}_{j}` is L's entry in the row
/// of coordinate i and the column of coordinate j. Every chain has fewer than N terms, at
/// most `MAX_TREE_COORDINATES` or `MAX_DOF`, below the emitter's `MAX_CHAIN`, so none needs splitting.
pub(super) fn emit(n: usize, nz: &[Vec<bool>]) -> Solve {
    let c = |p: usize| n - 1 - p;
    let name = |prefix: &str, p: usize, r: usize| format_ident!("{prefix}{}_{}", c(p), c(r));
    let one = |prefix: &str, p: usize| format_ident!("{prefix}{}", c(p));
    let idx = |p: usize| proc_macro2::Literal::usize_unsuffixed(c(p));
    let mut stmts = TokenStream::new();
    let mut ops = 0;
    for j in 0..n {
        let jj = idx(j);
        // d_j = m_jj − Σ_k l_jk w_jk, w_jk = l_jk d_k, k the earlier positions.
        let mut d = quote!(m[(#jj, #jj)]);
        for k in (0..j).filter(|&k| nz[j][k]) {
            let (l, w) = (name("l", j, k), name("w", j, k));
            d = quote!(#d - #l * #w);
            ops += 2;
        }
        let (dj, inv) = (one("d", j), one("inv", j));
        stmts.extend(quote! {
            let #dj = #d;
            if !(#dj.is_finite() && #dj > 0.0) {
                return Err(DynamicsError::NotPositiveDefinite { index: #jj, pivot: #dj });
            }
            let #inv = 1.0 / #dj;
        });
        ops += 1;
        for i in ((j + 1)..n).filter(|&i| nz[i][j]) {
            let ii = idx(i);
            let mut s = quote!(m[(#ii, #jj)]);
            for k in (0..j).filter(|&k| nz[i][k] && nz[j][k]) {
                let (l, w) = (name("l", i, k), name("w", j, k));
                s = quote!(#s - #l * #w);
                ops += 2;
            }
            let (w, l) = (name("w", i, j), name("l", i, j));
            stmts.extend(quote! {
                let #w = #s;
                let #l = #w * #inv;
            });
            ops += 1;
        }
    }
    // L f = b, then y = D⁻¹ f.
    for (i, row) in nz.iter().enumerate() {
        let ii = idx(i);
        let mut s = quote!(b[#ii]);
        for k in (0..i).filter(|&k| row[k]) {
            let (l, f) = (name("l", i, k), one("f", k));
            s = quote!(#s - #l * #f);
            ops += 2;
        }
        let (f, y, inv) = (one("f", i), one("y", i), one("inv", i));
        stmts.extend(quote!(let #f = #s; let #y = #f * #inv;));
        ops += 1;
    }
    // Lᵀ x = y.
    for i in (0..n).rev() {
        let y = one("y", i);
        let mut s = quote!(#y);
        for k in ((i + 1)..n).filter(|&k| nz[k][i]) {
            let (l, x) = (name("l", k, i), one("x", k));
            s = quote!(#s - #l * #x);
            ops += 2;
        }
        let x = one("x", i);
        stmts.extend(quote!(let #x = #s;));
    }
    let xs: Vec<TokenStream> = (0..n)
        .map(|i| {
            let x = format_ident!("x{i}");
            quote!(#x)
        })
        .collect();
    let x = super::vector(&xs);
    let doc = format!(
        " Solves M x = b by M = Lᵀ D L in straight-line code, pivots from the last coordinate to the first, skipping the entries of M and L that are zero for every q; {ops} operations. `m` must be this model's M(q): its structurally zero entries are not read."
    );
    // Without coordinates there is nothing to read and no pivot to fail.
    let (m, b, error_use) = if n == 0 {
        (quote!(_m), quote!(_b), TokenStream::new())
    } else {
        (
            quote!(m),
            quote!(b),
            quote!(
                use ::eldyn_runtime::DynamicsError;
            ),
        )
    };
    let tokens = quote! {
        #[doc = #doc]
        #[inline]
        fn solve_mass(
            &self,
            #m: &SMatrix<f64, N, N>,
            #b: &SVector<f64, N>,
        ) -> Result<SVector<f64, N>, ::eldyn_runtime::DynamicsError> {
            #error_use
            #stmts
            Ok(#x)
        }
    };
    Solve { tokens, ops }
}

#[cfg(test)]
mod tests {
    use super::pattern;

    /// A tree numbered parents before children: 0 → 1 → {2 → 3, 4}, and 0 → 5.
    const PARENT: [Option<usize>; 6] = [None, Some(0), Some(1), Some(2), Some(1), Some(0)];

    fn ancestor(a: usize, mut d: usize) -> bool {
        while let Some(p) = PARENT[d] {
            if p == a {
                return true;
            }
            d = p;
        }
        false
    }

    #[test]
    fn a_tree_factorises_without_fill_in_leaves_first() {
        let n = PARENT.len();
        // M_ij ≠ 0 exactly when one of i, j is an ancestor of the other.
        let coupled = |i: usize, j: usize| ancestor(i, j) || ancestor(j, i);
        let nz = pattern(n, coupled);
        for (p, row) in nz.iter().enumerate() {
            for (r, &entry) in row.iter().enumerate().take(p) {
                let (i, j) = (n - 1 - p, n - 1 - r);
                assert_eq!(entry, coupled(i, j), "coordinates {i}, {j}");
            }
        }
        // Root first, the order the runtime's LDLᵀ takes, would fill in every pair below
        // the root: the pattern of the reversed numbering shows it.
        let reversed = pattern(n, |i, j| coupled(n - 1 - i, n - 1 - j));
        let fill = (0..n)
            .flat_map(|p| (0..p).map(move |r| (p, r)))
            .filter(|&(p, r)| reversed[p][r] && !coupled(p, r))
            .count();
        assert!(fill > 0);
    }
}
