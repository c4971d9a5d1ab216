//! Supernodal multifrontal LDLᵀ factorisation without pivoting, with relaxed amalgamation, for
//! the KKT matrices of [`crate::kkt`].
//!
//! The elimination order is AMD's (the `amd` crate), postordered along the elimination tree so
//! that every supernode is a run of consecutive columns. Columns whose structures nest
//! (fundamental supernodes) are grouped, and a child group is merged into its parent while the
//! explicit zeros this adds stay few (CHOLMOD's relaxation rules). Each supernode is then
//! factored as a dense frontal matrix: its entries of the matrix and the update matrices of its
//! children are assembled (extend-add), its columns are eliminated by dense rank-one updates,
//! and the Schur complement of the rest (the update matrix) goes to the parent. The dense inner
//! loops run over contiguous memory, so the compiler vectorises them; the scalar up-looking
//! kernel of [`crate::ldl`] spends about eight instructions per multiply-add on indexed loads
//! and stores instead.
//!
//! There is no pivoting: the pivots are those of the up-looking factorisation in the same order,
//! up to rounding, and their signs give the inertia.

use crate::ldl::ZeroPivot;

/// CHOLMOD's relaxed-amalgamation parameters: a child is merged into its parent if the merged
/// supernode has at most `NRELAX[0]` columns, or at most `NRELAX[i]` columns and a fraction of
/// explicit zeros below `ZRELAX[i - 1]`, or any size and a fraction below `ZRELAX[2]`.
const NRELAX: [usize; 3] = [4, 16, 48];
const ZRELAX: [f64; 3] = [0.8, 0.1, 0.05];

/// The symbolic and numeric supernodal LDLᵀ factorisation of a symmetric matrix with a fixed
/// pattern.
pub struct Supernodal {
    n: usize,
    /// Elimination order: position k eliminates original index `perm[k]`.
    perm: Vec<usize>,
    /// Supernode s holds the columns `start[s]..start[s + 1]`.
    start: Vec<usize>,
    /// Row structure of each supernode (`rows[rows_ptr[s]..rows_ptr[s + 1]]`, in elimination
    /// positions): its own columns first, then the rows below, increasing.
    rows_ptr: Vec<usize>,
    rows: Vec<u32>,
    /// Dense m × k column-major block of L of each supernode (unit diagonal not stored
    /// separately: the diagonal slots hold D during factorisation and are not read by the
    /// solves).
    l_ptr: Vec<usize>,
    l_val: Vec<f64>,
    /// Matrix entries of each supernode: index into the input values and offset in the front.
    a_ptr: Vec<usize>,
    a_src: Vec<u32>,
    a_dst: Vec<u32>,
    /// Extend-add map of each supernode's packed update matrix (`ea[ea_ptr[s]..ea_ptr[s + 1]]`,
    /// one entry per packed entry, in packed order): its offset in the parent's panel for the
    /// first `ea_split[s]` entries (the child's columns that fall in the parent's pivots come
    /// first, as its local positions increase), in the parent's update matrix (leading
    /// dimension `up`) for the rest.
    ea_ptr: Vec<usize>,
    ea_split: Vec<usize>,
    ea: Vec<u32>,
    /// Number of children of each supernode (their update matrices are on top of the stack).
    children: Vec<u32>,
    /// Supernodes of one column without children whose every front entry is one matrix entry
    /// (the trot's single inequality rows, 864 of its 1072 supernodes): factored by a short
    /// path of their own ([`Supernodal::factor`]).
    simple_leaf: Vec<bool>,
    /// Elimination positions that may start a 2 × 2 pivot with the next one.
    pair_first: Vec<bool>,
    /// D: its diagonal, and e[j] ≠ 0 where positions j, j + 1 form a 2 × 2 pivot
    /// [d_j e_j; e_j d_{j+1}] (e[j] = 0 otherwise).
    d: Vec<f64>,
    e: Vec<f64>,
    /// D⁻¹ in the same layout (diagonal and 2 × 2 off-diagonals), for the solves.
    d_inv: Vec<f64>,
    e_inv: Vec<f64>,
    positive: usize,
    fw: FrontWork,
    stack: Vec<f64>,
    stack_top: Vec<(usize, usize)>,
    work: Vec<f64>,
    /// Whether the dense kernels run with AVX2 and fused multiply-adds.
    fma: bool,
}

/// `dst -= Σ_p w[p] · src[p · ld + row0 ..][..dst.len()]`: the columns of a panel with leading
/// dimension `ld`, four at a time so that `dst` is loaded and stored once per four columns.
#[inline(always)]
fn rank_update<const FMA: bool>(dst: &mut [f64], src: &[f64], ld: usize, row0: usize, w: &[f64]) {
    let len = dst.len();
    let madd = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    let mut p = 0;
    while p + 4 <= w.len() {
        let (w0, w1, w2, w3) = (w[p], w[p + 1], w[p + 2], w[p + 3]);
        if w0 != 0.0 || w1 != 0.0 || w2 != 0.0 || w3 != 0.0 {
            let c0 = &src[p * ld + row0..][..len];
            let c1 = &src[(p + 1) * ld + row0..][..len];
            let c2 = &src[(p + 2) * ld + row0..][..len];
            let c3 = &src[(p + 3) * ld + row0..][..len];
            for i in 0..len {
                let s = madd(w3, c3[i], madd(w2, c2[i], madd(w1, c1[i], w0 * c0[i])));
                dst[i] -= s;
            }
        }
        p += 4;
    }
    while p < w.len() {
        let w0 = w[p];
        if w0 != 0.0 {
            let c0 = &src[p * ld + row0..][..len];
            for i in 0..len {
                dst[i] = madd(-w0, c0[i], dst[i]);
            }
        }
        p += 1;
    }
}

/// Rows of the update matrices are padded to a multiple of this for the Schur-complement
/// micro-kernel.
const PAD: usize = 8;

/// A front without children and at most this many rows below its columns writes its update
/// matrix directly onto the stack (the trot's KKT matrix has 961 such leaves of 1–2 columns
/// and about 5 rows, for which the padded kernel's set-up costs more than its arithmetic).
const LEAF_ROWS: usize = 16;

/// Work space of one front.
#[derive(Default)]
struct FrontWork {
    /// The Schur complement (update matrix) of the front, `up` × `up` column-major.
    upd: Vec<f64>,
    /// The rows below the pivots of the front's columns of L, zero-padded to `up` rows.
    lp: Vec<f64>,
    /// d_p L(c + j, p) for column blocks of four: `wp[(cb · k + p) · 4 + j]`.
    wp: Vec<f64>,
    /// d_p L(j, p) of the column being updated in the panel.
    w: Vec<f64>,
}

/// Bunch–Kaufman's threshold: a candidate pair is taken as a 2 × 2 pivot when its first
/// diagonal is below this fraction of its off-diagonal entry.
const BK_ALPHA: f64 = 0.6404;

/// The pivots of one front: D's diagonal, its 2 × 2 off-diagonals, and the positions that may
/// start a 2 × 2 pivot (all local to the front).
struct Pivots<'a> {
    d: &'a mut [f64],
    e: &'a mut [f64],
    pair_first: &'a [bool],
}

/// Row `row` of L D over the panel's first `j` columns into `w` (D block diagonal).
#[inline(always)]
fn ld_row(w: &mut [f64], panel: &[f64], m: usize, j: usize, row: usize, d: &[f64], e: &[f64]) {
    let mut p = 0;
    while p < j {
        let lp = panel[p * m + row];
        if e[p] != 0.0 {
            let lq = panel[(p + 1) * m + row];
            w[p] = d[p] * lp + e[p] * lq;
            w[p + 1] = e[p] * lp + d[p + 1] * lq;
            p += 2;
        } else {
            w[p] = d[p] * lp;
            p += 1;
        }
    }
}

/// The R × 4 block of the update matrix at rows r.., columns c.. (leading dimension `up`) set
/// to −Σ_p L(r + i, p) (L D)(c + j, p): `lp` holds L by columns, `wb` (L D) for these four
/// columns packed by p. Written, not accumulated: the children's contributions to these rows
/// are added afterwards, so the update matrix needs no zeroing.
#[inline(always)]
fn schur_block<const R: usize, const FMA: bool>(
    lp: &[f64],
    wb: &[f64],
    upd: &mut [f64],
    up: usize,
    k: usize,
    r: usize,
    c: usize,
) {
    let madd = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    let mut acc = [[0.0f64; R]; 4];
    for p in 0..k {
        let lv: &[f64; R] = lp[p * up + r..p * up + r + R].try_into().unwrap();
        let wv: &[f64; 4] = wb[p * 4..p * 4 + 4].try_into().unwrap();
        for jj in 0..4 {
            for ii in 0..R {
                acc[jj][ii] = madd(lv[ii], wv[jj], acc[jj][ii]);
            }
        }
    }
    for (jj, a) in acc.iter().enumerate() {
        let dst: &mut [f64; R] = (&mut upd[(c + jj) * up + r..(c + jj) * up + r + R])
            .try_into()
            .unwrap();
        for ii in 0..R {
            dst[ii] = -a[ii];
        }
    }
}

/// A 1 × 1 pivot on `col[0]` (the column from its diagonal down): checked, counted, stored,
/// the column below it scaled.
#[inline(always)]
fn pivot_1x1(col: &mut [f64], d: &mut f64, positive: &mut usize) -> bool {
    let dj = col[0];
    if dj == 0.0 || !dj.is_finite() {
        return false;
    }
    if dj > 0.0 {
        *positive += 1;
    }
    *d = dj;
    let dinv = 1.0 / dj;
    for v in &mut col[1..] {
        *v *= dinv;
    }
    true
}

/// The dense part of one supernode: LDLᵀ of its m × k panel `l` (column-major, the matrix and
/// the children's contributions assembled; L overwrites it, D in `piv`), and the Schur
/// complement of the rows below, subtracted from the `up` × `up` update matrix in `fw.upd`
/// (u = m − k rows used). A candidate pair (j, j + 1) becomes a 2 × 2 pivot when
/// |A(j, j)| < α |A(j + 1, j)| after the updates (α of Bunch–Kaufman). The number of positive
/// pivots, or the local position of a zero (or non-finite, or singular 2 × 2) one.
#[inline(always)]
fn factor_front<const FMA: bool>(
    l: &mut [f64],
    m: usize,
    k: usize,
    piv: Pivots<'_>,
    fw: &mut FrontWork,
    packed: Option<&mut Vec<f64>>,
) -> Result<usize, usize> {
    let Pivots { d, e, pair_first } = piv;
    let mut positive = 0;
    let madd = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    fw.w.resize(k, 0.0);
    let w = &mut fw.w;
    // The panel, left-looking: column j is updated by the columns before it, then pivoted.
    let mut j = 0;
    while j < k {
        let (panel, rest) = l.split_at_mut(j * m);
        ld_row(w, panel, m, j, j, d, e);
        rank_update::<FMA>(&mut rest[j..m], panel, m, j, &w[..j]);
        e[j] = 0.0;
        if !pair_first[j] {
            if !pivot_1x1(&mut rest[j..m], &mut d[j], &mut positive) {
                return Err(j);
            }
            j += 1;
            continue;
        }
        ld_row(w, panel, m, j, j + 1, d, e);
        rank_update::<FMA>(&mut rest[m + j + 1..2 * m], panel, m, j + 1, &w[..j]);
        let (cj, cn) = rest.split_at_mut(m);
        let (a, b, c) = (cj[j], cj[j + 1], cn[j + 1]);
        e[j + 1] = 0.0;
        if a.abs() < BK_ALPHA * b.abs() {
            let det = a * c - b * b;
            if det == 0.0 || !det.is_finite() {
                return Err(j);
            }
            positive += if det < 0.0 {
                1
            } else if a + c > 0.0 {
                2
            } else {
                0
            };
            (d[j], d[j + 1], e[j]) = (a, c, b);
            for i in j + 2..m {
                let (x, y) = (cj[i], cn[i]);
                cj[i] = (x * c - y * b) / det;
                cn[i] = (y * a - x * b) / det;
            }
            cj[j + 1] = 0.0;
        } else {
            // Two 1 × 1 pivots; the second column still needs the first one's update.
            if !pivot_1x1(&mut cj[j..m], &mut d[j], &mut positive) {
                return Err(j);
            }
            let wj = d[j] * cj[j + 1];
            for (x, &v) in cn[j + 1..m].iter_mut().zip(&cj[j + 1..m]) {
                *x = madd(-wj, v, *x);
            }
            if !pivot_1x1(&mut cn[j + 1..m], &mut d[j + 1], &mut positive) {
                return Err(j + 1);
            }
        }
        j += 2;
    }
    let u = m - k;
    if u == 0 {
        return Ok(positive);
    }
    if let Some(out) = packed {
        // A small front without children: its update matrix straight onto the stack, packed
        // by columns (lower triangle), without the padded panels of the kernel below.
        if k == 1 {
            let col = &l[k..m];
            for (c, &lc) in col.iter().enumerate() {
                let wc = -d[0] * lc;
                out.extend(col[c..].iter().map(|&lr| lr * wc));
            }
            return Ok(positive);
        }
        for c in 0..u {
            ld_row(w, l, m, k, k + c, d, e);
            for r in c..u {
                let mut acc = 0.0;
                for p in 0..k {
                    acc = madd(l[p * m + k + r], w[p], acc);
                }
                out.push(-acc);
            }
        }
        return Ok(positive);
    }
    let up = u.div_ceil(PAD) * PAD;
    // The rows below the pivots, padded with zeros, and d_p L packed by blocks of four
    // columns (its padding rows zero too).
    if fw.lp.len() < up * k {
        fw.lp.resize(up * k, 0.0);
        fw.wp.resize(up * k, 0.0);
    }
    for p in 0..k {
        fw.lp[p * up..p * up + u].copy_from_slice(&l[p * m + k..(p + 1) * m]);
        fw.lp[p * up + u..(p + 1) * up].fill(0.0);
    }
    // (L D)(i, p), D block diagonal, for rows i in blocks of four (the padding rows zero):
    // block b holds the k × 4 values at wp[b · 4k ..], by p. Pivot by pivot, the full blocks
    // without a branch per entry, then the last partial one.
    let wp = &mut fw.wp[..up * k];
    let (full, rem) = (u / 4, u % 4);
    wp[full * 4 * k..].fill(0.0);
    let mut p = 0;
    while p < k {
        let cp = &l[p * m + k..(p + 1) * m];
        if e[p] != 0.0 {
            let cq = &l[(p + 1) * m + k..(p + 2) * m];
            let (dp, ep, dq) = (d[p], e[p], d[p + 1]);
            for b in 0..full {
                let blk: &mut [f64; 8] = (&mut wp[b * 4 * k + p * 4..b * 4 * k + p * 4 + 8])
                    .try_into()
                    .unwrap();
                let x: &[f64; 4] = cp[4 * b..4 * b + 4].try_into().unwrap();
                let y: &[f64; 4] = cq[4 * b..4 * b + 4].try_into().unwrap();
                for i in 0..4 {
                    blk[i] = dp * x[i] + ep * y[i];
                    blk[4 + i] = ep * x[i] + dq * y[i];
                }
            }
            let o = full * 4 * k + p * 4;
            for i in 0..rem {
                let (x, y) = (cp[4 * full + i], cq[4 * full + i]);
                wp[o + i] = dp * x + ep * y;
                wp[o + 4 + i] = ep * x + dq * y;
            }
            p += 2;
        } else {
            let dp = d[p];
            for b in 0..full {
                let blk: &mut [f64; 4] = (&mut wp[b * 4 * k + p * 4..b * 4 * k + p * 4 + 4])
                    .try_into()
                    .unwrap();
                let x: &[f64; 4] = cp[4 * b..4 * b + 4].try_into().unwrap();
                for i in 0..4 {
                    blk[i] = dp * x[i];
                }
            }
            let o = full * 4 * k + p * 4;
            for i in 0..rem {
                wp[o + i] = dp * cp[4 * full + i];
            }
            p += 1;
        }
    }
    let (lp, wp, upd) = (&fw.lp, &fw.wp, &mut fw.upd);
    // Blocks of 4 columns; in each, blocks of 8 (then 4) rows from the diagonal block down.
    for cb in 0..up / 4 {
        let c = cb * 4;
        let wb = &wp[cb * k * 4..(cb + 1) * k * 4];
        let mut r = c;
        while r + 8 <= up {
            schur_block::<8, FMA>(lp, wb, upd, up, k, r, c);
            r += 8;
        }
        if r < up {
            schur_block::<4, FMA>(lp, wb, upd, up, k, r, c);
        }
    }
    Ok(positive)
}

/// [`factor_front`] with the AVX2 + FMA kernels where `fma` (the CPU has them), the portable
/// ones otherwise.
fn factor_front_best(
    fma: bool,
    l: &mut [f64],
    m: usize,
    k: usize,
    piv: Pivots<'_>,
    fw: &mut FrontWork,
    packed: Option<&mut Vec<f64>>,
) -> Result<usize, usize> {
    #[cfg(target_arch = "x86_64")]
    if fma {
        // SAFETY: `fma` is set only where the CPU has AVX2 and FMA (`has_fma`).
        return unsafe { factor_front_fma(l, m, k, piv, fw, packed) };
    }
    let _ = fma;
    factor_front::<false>(l, m, k, piv, fw, packed)
}

/// [`factor_front`] compiled for AVX2 with fused multiply-adds.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn factor_front_fma(
    l: &mut [f64],
    m: usize,
    k: usize,
    piv: Pivots<'_>,
    fw: &mut FrontWork,
    packed: Option<&mut Vec<f64>>,
) -> Result<usize, usize> {
    factor_front::<true>(l, m, k, piv, fw, packed)
}

/// Whether this CPU runs the AVX2 + FMA kernels (`ARGOS_NO_FMA` set: never, for comparisons).
fn has_fma() -> bool {
    if std::env::var_os("ARGOS_NO_FMA").is_some() {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Columns of a sparse pattern stored flat: column k is `val[ptr[k]..ptr[k + 1]]`.
struct Columns<T> {
    ptr: Vec<usize>,
    val: Vec<T>,
}

impl<T: Copy + Default> Columns<T> {
    /// The columns of `(column, value)` items, in the order given within each column.
    fn from_items(n: usize, items: impl Iterator<Item = (usize, T)> + Clone) -> Columns<T> {
        let mut ptr = vec![0usize; n + 1];
        for (c, _) in items.clone() {
            ptr[c + 1] += 1;
        }
        for c in 0..n {
            ptr[c + 1] += ptr[c];
        }
        let mut next = ptr.clone();
        let mut val = vec![T::default(); ptr[n]];
        for (c, v) in items {
            val[next[c]] = v;
            next[c] += 1;
        }
        Columns { ptr, val }
    }

    fn col(&self, k: usize) -> &[T] {
        &self.val[self.ptr[k]..self.ptr[k + 1]]
    }
}

/// Elimination tree and the number of entries below the diagonal in each column of L of the
/// matrix whose upper triangle, permuted, has in column k the rows `upper.col(k)` (< k).
fn etree_counts(n: usize, upper: &Columns<usize>) -> (Vec<usize>, Vec<usize>) {
    let mut parent = vec![usize::MAX; n];
    let mut count = vec![0usize; n];
    let mut mark = vec![usize::MAX; n];
    for k in 0..n {
        mark[k] = k;
        for &r in upper.col(k) {
            let mut i = r;
            while mark[i] != k {
                if parent[i] == usize::MAX {
                    parent[i] = k;
                }
                count[i] += 1;
                mark[i] = k;
                i = parent[i];
            }
        }
    }
    (parent, count)
}

/// The (lower, higher) permuted positions and input index of each stored entry of the upper
/// triangle (r ≤ c).
fn permuted_entries<'a>(
    colptr: &'a [usize],
    rowval: &'a [usize],
    iperm: &'a [usize],
) -> impl Iterator<Item = (usize, usize, usize)> + Clone + 'a {
    (0..colptr.len() - 1).flat_map(move |c| {
        (colptr[c]..colptr[c + 1]).filter_map(move |k| {
            let r = rowval[k];
            (r <= c).then(|| {
                let (pr, pc) = (iperm[r], iperm[c]);
                (pr.min(pc), pr.max(pc), k)
            })
        })
    })
}

/// Strictly upper entries of each column of the matrix permuted by `iperm` (rows < column).
fn permuted_upper(n: usize, colptr: &[usize], rowval: &[usize], iperm: &[usize]) -> Columns<usize> {
    let items = permuted_entries(colptr, rowval, iperm)
        .filter(|&(lo, hi, _)| lo != hi)
        .map(|(lo, hi, _)| (hi, lo));
    Columns::from_items(n, items)
}

/// Lower-triangle columns of the permuted matrix: (row ≥ column, input index), diagonal
/// included.
fn permuted_lower(
    n: usize,
    colptr: &[usize],
    rowval: &[usize],
    iperm: &[usize],
) -> Columns<(usize, usize)> {
    let items = permuted_entries(colptr, rowval, iperm).map(|(lo, hi, k)| (lo, (hi, k)));
    Columns::from_items(n, items)
}

/// AMD's order of the graph in which each pair is one node, the pairs expanded (first index,
/// then second).
fn order(
    n: usize,
    colptr: &[usize],
    rowval: &[usize],
    pairs: &[(usize, usize)],
) -> Option<Vec<usize>> {
    if pairs.is_empty() {
        return amd::order(n, colptr, rowval, &amd::Control::default())
            .ok()
            .map(|r| r.0);
    }
    // Node of each index: pairs first (node of (i, j) = its position), then the others.
    let mut node = vec![usize::MAX; n];
    for (q, &(i, j)) in pairs.iter().enumerate() {
        if i == j || i >= n || j >= n || node[i] != usize::MAX || node[j] != usize::MAX {
            return None;
        }
        node[i] = q;
        node[j] = q;
    }
    // Members of each node: (i, j) for a pair, (i, usize::MAX) for a single index.
    let mut members: Vec<(usize, usize)> = Vec::with_capacity(n);
    members.extend_from_slice(pairs);
    for i in 0..n {
        if node[i] == usize::MAX {
            node[i] = members.len();
            members.push((i, usize::MAX));
        }
    }
    let nn = members.len();
    // The compressed upper triangle: column b holds the nodes a ≤ b adjacent to it (b itself
    // included), sorted, without duplicates; built flat by counting.
    let mut ptr = vec![0usize; nn + 1];
    for c in 0..n {
        for &r in &rowval[colptr[c]..colptr[c + 1]] {
            ptr[node[r].max(node[c]) + 1] += 1;
        }
    }
    for b in 0..nn {
        ptr[b + 1] += ptr[b] + 1;
    }
    let mut next: Vec<usize> = ptr[..nn].to_vec();
    let mut val = vec![0usize; ptr[nn]];
    for b in 0..nn {
        val[next[b]] = b;
        next[b] += 1;
    }
    for c in 0..n {
        for &r in &rowval[colptr[c]..colptr[c + 1]] {
            let (a, b) = (node[r].min(node[c]), node[r].max(node[c]));
            val[next[b]] = a;
            next[b] += 1;
        }
    }
    let (mut cp, mut rv) = (Vec::with_capacity(nn + 1), Vec::with_capacity(val.len()));
    cp.push(0usize);
    for b in 0..nn {
        let col = &mut val[ptr[b]..ptr[b + 1]];
        col.sort_unstable();
        let mut last = usize::MAX;
        for &a in col.iter() {
            if a != last {
                rv.push(a);
                last = a;
            }
        }
        cp.push(rv.len());
    }
    let (node_order, _, _) = amd::order(nn, &cp, &rv, &amd::Control::default()).ok()?;
    let mut perm = Vec::with_capacity(n);
    for &q in &node_order {
        let (i, j) = members[q];
        perm.push(i);
        if j != usize::MAX {
            perm.push(j);
        }
    }
    Some(perm)
}

impl Supernodal {
    /// The symbolic factorisation of the symmetric matrix whose upper triangle has the CSC
    /// pattern (`colptr`, `rowval`, no duplicates). None if AMD rejects the pattern.
    ///
    /// Each `pairs` entry (i, j) (distinct indices, A(i, j) structurally non-zero, every index
    /// in at most one pair) is eliminated as i immediately followed by j, in one supernode, so
    /// that the factorisation may take them as a 2 × 2 pivot: AMD orders the graph in which each
    /// pair is one node.
    pub fn new(
        n: usize,
        colptr: &[usize],
        rowval: &[usize],
        pairs: &[(usize, usize)],
    ) -> Option<Supernodal> {
        let amd_perm = order(n, colptr, rowval, pairs)?;
        let mut iperm = vec![0usize; n];
        for (k, &p) in amd_perm.iter().enumerate() {
            iperm[p] = k;
        }
        // Postorder the elimination tree (children in increasing order: AMD's order is kept
        // where it already is a postorder).
        let upper = permuted_upper(n, colptr, rowval, &iperm);
        let (amd_parent, amd_count) = etree_counts(n, &upper);
        let parent = &amd_parent;
        let mut head = vec![usize::MAX; n];
        let mut next = vec![usize::MAX; n];
        for j in (0..n).rev() {
            if parent[j] != usize::MAX {
                next[j] = head[parent[j]];
                head[parent[j]] = j;
            }
        }
        let mut post = Vec::with_capacity(n);
        let mut stack = Vec::new();
        for root in (0..n).filter(|&j| parent[j] == usize::MAX) {
            stack.push(root);
            while let Some(&j) = stack.last() {
                let c = head[j];
                if c == usize::MAX {
                    post.push(j);
                    stack.pop();
                } else {
                    head[j] = next[c];
                    stack.push(c);
                }
            }
        }
        let perm: Vec<usize> = post.iter().map(|&k| amd_perm[k]).collect();
        for (k, &p) in perm.iter().enumerate() {
            iperm[p] = k;
        }
        let lower = permuted_lower(n, colptr, rowval, &iperm);
        // A postorder is an equivalent reordering: the elimination tree of the postordered
        // matrix is AMD's relabelled, and the column counts of L move with their columns.
        let mut new_pos = vec![0usize; n];
        for (k, &j) in post.iter().enumerate() {
            new_pos[j] = k;
        }
        let mut parent = vec![usize::MAX; n];
        let mut count = vec![0usize; n];
        for (k, &j) in post.iter().enumerate() {
            if amd_parent[j] != usize::MAX {
                parent[k] = new_pos[amd_parent[j]];
            }
            count[k] = amd_count[j];
        }
        debug_assert!(
            etree_counts(n, &permuted_upper(n, colptr, rowval, &iperm))
                == (parent.clone(), count.clone()),
            "the relabelled elimination tree is the postordered matrix's"
        );
        // Elimination positions that start a pair (the second follows it).
        let mut pair_first = vec![false; n];
        for &(i, j) in pairs {
            if iperm[j] != iperm[i] + 1 || parent[iperm[i]] != iperm[j] {
                return None;
            }
            pair_first[iperm[i]] = true;
        }
        let mut nchild = vec![0usize; n];
        for j in 0..n {
            if parent[j] != usize::MAX {
                nchild[parent[j]] += 1;
            }
        }
        // Fundamental supernodes.
        let mut fund = vec![0usize];
        for j in 1..n {
            let chain = parent[j - 1] == j && count[j - 1] == count[j] + 1 && nchild[j] == 1;
            if !chain {
                fund.push(j);
            }
        }
        fund.push(n);
        // Relaxed amalgamation, bottom up: the group just before a fundamental supernode is its
        // last child if the tree parent of the group's last column is its first column.
        let mut start = vec![0usize];
        // True (structurally non-zero) entries of the current last group.
        let mut g_true = 0usize;
        for f in 0..fund.len() - 1 {
            let (a, b) = (fund[f], fund[f + 1]);
            let k = b - a;
            let m = count[a] + 1;
            let true_entries: usize = (a..b).map(|j| count[j] + 1).sum();
            let last = *start.last().unwrap();
            let merge = f > 0
                && parent[a - 1] == a
                && (pair_first[a - 1] || {
                    let kk = (a - last) + k;
                    let mm = (a - last) + m;
                    let total = kk * mm - kk * (kk - 1) / 2;
                    let zeros = total.saturating_sub(g_true + true_entries);
                    let z = zeros as f64 / total as f64;
                    kk <= NRELAX[0]
                        || (kk <= NRELAX[1] && z < ZRELAX[0])
                        || (kk <= NRELAX[2] && z < ZRELAX[1])
                        || z < ZRELAX[2]
                });
            if merge {
                g_true += true_entries;
            } else {
                if f > 0 {
                    start.push(a);
                }
                g_true = true_entries;
            }
        }
        start.push(n);
        let ns = start.len() - 1;
        let mut col_sn = vec![0u32; n];
        for s in 0..ns {
            for j in start[s]..start[s + 1] {
                col_sn[j] = s as u32;
            }
        }
        // Row structures: own columns, then the rows of the matrix and of the children below.
        let mut rows_ptr = Vec::with_capacity(ns + 1);
        rows_ptr.push(0usize);
        let mut rows: Vec<u32> = Vec::with_capacity(2 * n);
        let mut mark = vec![usize::MAX; n];
        // Children of each supernode as linked lists (first child, next sibling): a child
        // precedes its parent, so every list is complete when its parent is reached.
        let mut first_kid = vec![usize::MAX; ns];
        let mut next_kid = vec![usize::MAX; ns];
        let mut children = vec![0u32; ns];
        let mut below = Vec::new();
        let mut sparent = vec![usize::MAX; ns];
        for s in 0..ns {
            let (a, b) = (start[s], start[s + 1]);
            below.clear();
            for j in a..b {
                mark[j] = s;
            }
            for j in a..b {
                for &(i, _) in lower.col(j) {
                    if mark[i] != s {
                        mark[i] = s;
                        below.push(i);
                    }
                }
            }
            let mut c = first_kid[s];
            while c != usize::MAX {
                let (ca, cb) = (start[c], start[c + 1]);
                let ck = cb - ca;
                for &i in &rows[rows_ptr[c] + ck..rows_ptr[c + 1]] {
                    let i = i as usize;
                    if mark[i] != s {
                        mark[i] = s;
                        below.push(i);
                    }
                }
                c = next_kid[c];
            }
            below.sort_unstable();
            rows.extend((a..b).map(|j| j as u32));
            rows.extend(below.iter().map(|&i| i as u32));
            rows_ptr.push(rows.len());
            if let Some(&first) = below.first() {
                let p = col_sn[first] as usize;
                sparent[s] = p;
                next_kid[s] = first_kid[p];
                first_kid[p] = s;
                children[p] += 1;
            }
        }
        // Local positions, matrix entries, extend-add maps.
        let mut pos = vec![0u32; n];
        let nnz = colptr[n];
        let mut a_ptr = Vec::with_capacity(ns + 1);
        a_ptr.push(0usize);
        let (mut a_src, mut a_dst) = (Vec::with_capacity(nnz), Vec::with_capacity(nnz));
        let mut l_ptr = Vec::with_capacity(ns + 1);
        l_ptr.push(0usize);
        let mut rel_ptr = Vec::with_capacity(ns + 1);
        rel_ptr.push(0usize);
        let mut rel = Vec::with_capacity(rows.len());
        for s in 0..ns {
            let (a, b) = (start[s], start[s + 1]);
            let r = &rows[rows_ptr[s]..rows_ptr[s + 1]];
            let m = r.len();
            l_ptr.push(l_ptr[s] + m * (b - a));
            for (li, &i) in r.iter().enumerate() {
                pos[i as usize] = li as u32;
            }
            for j in a..b {
                for &(i, src) in lower.col(j) {
                    a_src.push(src as u32);
                    // Every entry of the supernode's columns lies in its panel (i ≥ j).
                    a_dst.push((pos[i] as usize + (j - a) * m) as u32);
                }
            }
            a_ptr.push(a_src.len());
        }
        for s in 0..ns {
            let k = start[s + 1] - start[s];
            if sparent[s] != usize::MAX {
                let p = sparent[s];
                let pr = &rows[rows_ptr[p]..rows_ptr[p + 1]];
                for (li, &i) in pr.iter().enumerate() {
                    pos[i as usize] = li as u32;
                }
                for &i in &rows[rows_ptr[s] + k..rows_ptr[s + 1]] {
                    rel.push(pos[i as usize]);
                }
            }
            rel_ptr.push(rel.len());
        }
        // The extend-add maps, from the parents' local positions.
        let mut ea_ptr = Vec::with_capacity(ns + 1);
        ea_ptr.push(0usize);
        let mut ea_split = vec![0usize; ns];
        let mut ea: Vec<u32> = Vec::new();
        for s in 0..ns {
            if sparent[s] != usize::MAX {
                let p = sparent[s];
                let kp = start[p + 1] - start[p];
                let mp = rows_ptr[p + 1] - rows_ptr[p];
                let upp = (mp - kp).div_ceil(PAD) * PAD;
                let r = &rel[rel_ptr[s]..rel_ptr[s + 1]];
                for (cc, &lc) in r.iter().enumerate() {
                    let lc = lc as usize;
                    if lc < kp {
                        ea.extend(r[cc..].iter().map(|&ri| (lc * mp + ri as usize) as u32));
                        ea_split[s] = ea.len() - ea_ptr[s];
                    } else {
                        ea.extend(
                            r[cc..]
                                .iter()
                                .map(|&ri| ((lc - kp) * upp + ri as usize - kp) as u32),
                        );
                    }
                }
            }
            ea_ptr.push(ea.len());
        }
        // Every front entry of a one-column leaf is a stored entry of its column (its rows are
        // that column's, the diagonal among them where stored): then the front is written
        // rather than zeroed and summed into.
        let simple_leaf = (0..ns)
            .map(|s| {
                let m = rows_ptr[s + 1] - rows_ptr[s];
                start[s + 1] - start[s] == 1
                    && children[s] == 0
                    && !pair_first[start[s]]
                    && a_ptr[s + 1] - a_ptr[s] == m
            })
            .collect();
        let total = l_ptr[ns];
        Some(Supernodal {
            n,
            perm,
            start,
            rows_ptr,
            rows,
            l_ptr,
            l_val: vec![0.0; total],
            a_ptr,
            a_src,
            a_dst,
            ea_ptr,
            ea_split,
            ea,
            children,
            simple_leaf,
            pair_first,
            d: vec![0.0; n],
            e: vec![0.0; n],
            d_inv: vec![0.0; n],
            e_inv: vec![0.0; n],
            positive: 0,
            fw: FrontWork::default(),
            stack: Vec::new(),
            stack_top: Vec::new(),
            work: vec![0.0; n],
            fma: has_fma(),
        })
    }

    /// Number of supernodes.
    pub fn supernodes(&self) -> usize {
        self.start.len() - 1
    }

    /// Number of stored entries of L below the diagonal (explicit zeros of the amalgamation
    /// included).
    pub fn nnz_l(&self) -> usize {
        (0..self.supernodes())
            .map(|s| {
                let k = self.start[s + 1] - self.start[s];
                let m = self.rows_ptr[s + 1] - self.rows_ptr[s];
                k * m - k * (k + 1) / 2
            })
            .sum()
    }

    /// Multiply-adds of one numeric factorisation (explicit zeros included).
    pub fn multiply_adds(&self) -> usize {
        (0..self.supernodes())
            .map(|s| {
                let k = self.start[s + 1] - self.start[s];
                let m = self.rows_ptr[s + 1] - self.rows_ptr[s];
                (0..k).map(|j| (m - j - 1) * (m - j) / 2).sum::<usize>()
            })
            .sum()
    }

    /// The off-diagonals of D's 2 × 2 pivots (`e[j]` ≠ 0: positions j, j + 1).
    pub fn offdiag(&self) -> &[f64] {
        &self.e
    }

    /// The elimination order: position k eliminates original index `perm()[k]`.
    pub fn perm(&self) -> &[usize] {
        &self.perm
    }

    /// Number of positive pivots of the last successful factorisation.
    pub fn positive(&self) -> usize {
        self.positive
    }

    /// The pivots D in elimination order.
    pub fn pivots(&self) -> &[f64] {
        &self.d
    }

    /// Factors the matrix with these values of the pattern given to [`Supernodal::new`]; the
    /// number of positive pivots, or the position of a zero one.
    pub fn factor(&mut self, values: &[f64]) -> Result<usize, ZeroPivot> {
        let ns = self.supernodes();
        self.stack.clear();
        self.stack_top.clear();
        let mut positive = 0;
        for s in 0..ns {
            let c0 = self.start[s];
            if self.simple_leaf[s] {
                // One column, no children: the same arithmetic as `factor_front`'s packed
                // path (bit for bit), without its set-up.
                let l = &mut self.l_val[self.l_ptr[s]..self.l_ptr[s + 1]];
                for p in self.a_ptr[s]..self.a_ptr[s + 1] {
                    l[self.a_dst[p] as usize] = values[self.a_src[p] as usize];
                }
                if !pivot_1x1(l, &mut self.d[c0], &mut positive) {
                    return Err(ZeroPivot(c0));
                }
                self.e[c0] = 0.0;
                let col = &l[1..];
                let u = col.len();
                if u > 0 {
                    let off = self.stack.len();
                    self.stack.reserve(u * (u + 1) / 2);
                    let dj = self.d[c0];
                    for (c, &lc) in col.iter().enumerate() {
                        let wc = -dj * lc;
                        self.stack.extend(col[c..].iter().map(|&lr| lr * wc));
                    }
                    self.stack_top.push((off, s));
                }
                continue;
            }
            let k = self.start[s + 1] - c0;
            let m = self.rows_ptr[s + 1] - self.rows_ptr[s];
            let u = m - k;
            let up = u.div_ceil(PAD) * PAD;
            let l = &mut self.l_val[self.l_ptr[s]..self.l_ptr[s + 1]];
            l.fill(0.0);
            if self.fw.upd.len() < up * up {
                self.fw.upd.resize(up * up, 0.0);
            }
            for p in self.a_ptr[s]..self.a_ptr[s + 1] {
                l[self.a_dst[p] as usize] += values[self.a_src[p] as usize];
            }
            // Extend-add of the children's update matrices (packed lower triangles, on top of
            // the stack): their columns that fall in the panel now, the others into the
            // update matrix once the front has written it.
            let kids = self.stack_top.len() - self.children[s] as usize;
            // Each child's packed entries in order, through its extend-add map: the first
            // `ea_split` into the panel now, the rest into the update matrix once the front
            // has written it.
            let extend_add = |into_panel: bool, l: &mut [f64], upd: &mut [f64]| {
                for &(off, c) in &self.stack_top[kids..] {
                    let map = &self.ea[self.ea_ptr[c]..self.ea_ptr[c + 1]];
                    let vals = &self.stack[off..off + map.len()];
                    let sp = self.ea_split[c];
                    if into_panel {
                        for (&o, &v) in map[..sp].iter().zip(&vals[..sp]) {
                            l[o as usize] += v;
                        }
                    } else {
                        for (&o, &v) in map[sp..].iter().zip(&vals[sp..]) {
                            upd[o as usize] += v;
                        }
                    }
                }
            };
            extend_add(true, l, &mut self.fw.upd);
            let piv = Pivots {
                d: &mut self.d[c0..c0 + k],
                e: &mut self.e[c0..c0 + k],
                pair_first: &self.pair_first[c0..c0 + k],
            };
            if self.children[s] == 0 && u <= LEAF_ROWS {
                let off = self.stack.len();
                let r =
                    factor_front_best(self.fma, l, m, k, piv, &mut self.fw, Some(&mut self.stack));
                match r {
                    Ok(p) => positive += p,
                    Err(j) => return Err(ZeroPivot(c0 + j)),
                }
                if u > 0 {
                    self.stack_top.push((off, s));
                }
                continue;
            }
            let r = factor_front_best(self.fma, l, m, k, piv, &mut self.fw, None);
            match r {
                Ok(p) => positive += p,
                Err(j) => return Err(ZeroPivot(c0 + j)),
            }
            extend_add(false, l, &mut self.fw.upd);
            if let Some(&(off, _)) = self.stack_top.get(kids) {
                self.stack.truncate(off);
            }
            self.stack_top.truncate(kids);
            if u > 0 {
                let off = self.stack.len();
                for c in 0..u {
                    self.stack
                        .extend_from_slice(&self.fw.upd[c * up + c..c * up + u]);
                }
                self.stack_top.push((off, s));
            }
        }
        let mut j = 0;
        while j < self.n {
            if self.e[j] != 0.0 {
                let (a, b, c) = (self.d[j], self.e[j], self.d[j + 1]);
                let det = a * c - b * b;
                (self.d_inv[j], self.e_inv[j], self.d_inv[j + 1]) = (c / det, -b / det, a / det);
                self.e_inv[j + 1] = 0.0;
                j += 2;
            } else {
                (self.d_inv[j], self.e_inv[j]) = (1.0 / self.d[j], 0.0);
                j += 1;
            }
        }
        self.positive = positive;
        Ok(positive)
    }

    /// Solves A x = b in place with the last factorisation.
    pub fn solve(&mut self, b: &mut [f64]) {
        let n = self.n;
        let mut x = std::mem::take(&mut self.work);
        let mut t = std::mem::take(&mut self.fw.w);
        x.resize(n, 0.0);
        for k in 0..n {
            x[k] = b[self.perm[k]];
        }
        let sn = SolveData {
            start: &self.start,
            rows_ptr: &self.rows_ptr,
            rows: &self.rows,
            l_ptr: &self.l_ptr,
            l_val: &self.l_val,
            d_inv: &self.d_inv,
            e_inv: &self.e_inv,
        };
        solve_best(self.fma, &sn, &mut x, &mut t);
        for k in 0..n {
            b[self.perm[k]] = x[k];
        }
        self.work = x;
        self.fw.w = t;
    }
}

/// What the solves read of a factorisation.
struct SolveData<'a> {
    start: &'a [usize],
    rows_ptr: &'a [usize],
    rows: &'a [u32],
    l_ptr: &'a [usize],
    l_val: &'a [f64],
    d_inv: &'a [f64],
    e_inv: &'a [f64],
}

/// Σ_i a[i] b[i] with four partial sums (vectorisable).
#[inline(always)]
fn dot<const FMA: bool>(a: &[f64], b: &[f64]) -> f64 {
    let madd = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ta, tb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for q in 0..4 {
            acc[q] = madd(x[q], y[q], acc[q]);
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (&x, &y) in ta.iter().zip(tb) {
        s = madd(x, y, s);
    }
    s
}

/// [`dot`] of `a` with x gathered at `idx`, in the same order of operations.
#[inline(always)]
fn dot_gather<const FMA: bool>(a: &[f64], idx: &[u32], x: &[f64]) -> f64 {
    let madd = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    let len = a.len().min(idx.len());
    let (a, idx) = (&a[..len], &idx[..len]);
    let mut acc = [0.0f64; 4];
    let full = len / 4 * 4;
    for c in (0..full).step_by(4) {
        for q in 0..4 {
            acc[q] = madd(a[c + q], x[idx[c + q] as usize], acc[q]);
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for i in full..len {
        s = madd(a[i], x[idx[i] as usize], s);
    }
    s
}

/// L D Lᵀ x = b in elimination order, supernode by supernode: the triangle of a supernode's own
/// columns directly, its rows below as a dense product into `t` that is scattered once
/// (forward) or gathered once into `t` for dense dot products (backward).
#[inline(always)]
fn solve_kernel<const FMA: bool>(sn: &SolveData<'_>, x: &mut [f64], t: &mut Vec<f64>) {
    let madd = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    let n = x.len();
    let ns = sn.start.len() - 1;
    for s in 0..ns {
        let c0 = sn.start[s];
        let k = sn.start[s + 1] - c0;
        let r = &sn.rows[sn.rows_ptr[s] + k..sn.rows_ptr[s + 1]];
        let m = k + r.len();
        let l = &sn.l_val[sn.l_ptr[s]..sn.l_ptr[s + 1]];
        if k == 1 {
            // One column: its rows below take x_j times L directly (as through `t`).
            let xj = x[c0];
            for (&ri, &lv) in r.iter().zip(&l[1..]) {
                x[ri as usize] -= lv * xj;
            }
            continue;
        }
        let own = &mut x[c0..c0 + k];
        for j in 0..k {
            let xj = own[j];
            let col = &l[j * m + j + 1..j * m + k];
            for (o, &lv) in own[j + 1..].iter_mut().zip(col) {
                *o = madd(-lv, xj, *o);
            }
        }
        let u = r.len();
        if u == 0 {
            continue;
        }
        t.clear();
        t.resize(u, 0.0);
        // Four columns per pass over t, each entry still accumulated column by column.
        let mut j = 0;
        while j + 4 <= k {
            let (x0, x1, x2, x3) = (x[c0 + j], x[c0 + j + 1], x[c0 + j + 2], x[c0 + j + 3]);
            let l0 = &l[j * m + k..(j + 1) * m];
            let l1 = &l[(j + 1) * m + k..(j + 2) * m];
            let l2 = &l[(j + 2) * m + k..(j + 3) * m];
            let l3 = &l[(j + 3) * m + k..(j + 4) * m];
            for i in 0..u {
                t[i] = madd(
                    l3[i],
                    x3,
                    madd(l2[i], x2, madd(l1[i], x1, madd(l0[i], x0, t[i]))),
                );
            }
            j += 4;
        }
        for j in j..k {
            let xj = x[c0 + j];
            let col = &l[j * m + k..(j + 1) * m];
            for (ti, &lv) in t.iter_mut().zip(col) {
                *ti = madd(lv, xj, *ti);
            }
        }
        for (&ri, &ti) in r.iter().zip(t.iter()) {
            x[ri as usize] -= ti;
        }
    }
    let mut j = 0;
    while j < n {
        let b = sn.e_inv[j];
        if b != 0.0 {
            let (u, v) = (x[j], x[j + 1]);
            x[j] = sn.d_inv[j] * u + b * v;
            x[j + 1] = b * u + sn.d_inv[j + 1] * v;
            j += 2;
        } else {
            x[j] *= sn.d_inv[j];
            j += 1;
        }
    }
    for s in (0..ns).rev() {
        let c0 = sn.start[s];
        let k = sn.start[s + 1] - c0;
        let r = &sn.rows[sn.rows_ptr[s] + k..sn.rows_ptr[s + 1]];
        let m = k + r.len();
        let l = &sn.l_val[sn.l_ptr[s]..sn.l_ptr[s + 1]];
        if k == 1 {
            // One column: the dot product with x gathered on the fly (as through `t`).
            x[c0] -= dot_gather::<FMA>(&l[1..], r, x);
            continue;
        }
        t.clear();
        t.extend(r.iter().map(|&ri| x[ri as usize]));
        for j in (0..k).rev() {
            let col = &l[j * m..(j + 1) * m];
            let mut acc = dot::<FMA>(&col[k..], t);
            for i in j + 1..k {
                acc = madd(col[i], x[c0 + i], acc);
            }
            x[c0 + j] -= acc;
        }
    }
}

/// [`solve_kernel`] with AVX2 + FMA where `fma`.
fn solve_best(fma: bool, sn: &SolveData<'_>, x: &mut [f64], t: &mut Vec<f64>) {
    #[cfg(target_arch = "x86_64")]
    if fma {
        // SAFETY: `fma` is set only where the CPU has AVX2 and FMA (`has_fma`).
        return unsafe { solve_fma(sn, x, t) };
    }
    let _ = fma;
    solve_kernel::<false>(sn, x, t)
}

/// [`solve_kernel`] compiled for AVX2 with fused multiply-adds.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn solve_fma(sn: &SolveData<'_>, x: &mut [f64], t: &mut Vec<f64>) {
    solve_kernel::<true>(sn, x, t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ldl::Ldl;
    use crate::ldl::tests::csc;

    /// A random sparse symmetric quasi-definite matrix (upper CSC): a positive definite block
    /// of size n1 and a negative one of size n2 coupled by a sparse J.
    fn random_kkt(n1: usize, n2: usize, seed: u64) -> (usize, Vec<usize>, Vec<usize>, Vec<f64>) {
        let mut state = seed;
        let mut rnd = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64) / ((1u64 << 53) as f64)
        };
        let n = n1 + n2;
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            dense[i][i] = if i < n1 { 4.0 + rnd() } else { -0.5 - rnd() };
        }
        for i in 0..n {
            for j in 0..i {
                let both_primal = i < n1;
                let p = if both_primal {
                    0.02
                } else if j < n1 {
                    0.06
                } else {
                    0.0
                };
                if rnd() < p {
                    let v = rnd() - 0.5;
                    dense[i][j] = v;
                    dense[j][i] = v;
                }
            }
        }
        csc(&dense)
    }

    #[test]
    fn agrees_with_the_up_looking_factorisation() {
        for seed in 1..6 {
            let (n, colptr, rowval, vals) = random_kkt(120, 70, seed);
            let mut sn = Supernodal::new(n, &colptr, &rowval, &[]).unwrap();
            let mut up = Ldl::new(n, &colptr, &rowval, &vals).unwrap();
            assert_eq!(sn.factor(&vals), up.factor(&vals));
            assert_eq!(sn.positive(), 120);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let (mut x1, mut x2) = (b.clone(), b.clone());
            sn.solve(&mut x1);
            up.solve(&mut x2);
            for i in 0..n {
                assert!(
                    (x1[i] - x2[i]).abs() < 1e-10 * (1.0 + x2[i].abs()),
                    "{seed} {i}"
                );
            }
            // The residual of the supernodal solve, with the symmetric product of the upper CSC.
            let mut ax = vec![0.0; n];
            for c in 0..n {
                for p in colptr[c]..colptr[c + 1] {
                    let r = rowval[p];
                    ax[r] += vals[p] * x1[c];
                    if r != c {
                        ax[c] += vals[p] * x1[r];
                    }
                }
            }
            for i in 0..n {
                assert!((ax[i] - b[i]).abs() < 1e-11, "{seed} {i}: {}", ax[i] - b[i]);
            }
            assert!(sn.supernodes() < n);
        }
    }

    #[test]
    fn pairs_take_2x2_pivots_where_the_diagonal_vanishes() {
        // KKT matrix of min ½ Σ h_i x_i² subject to x_0 + x_1 = 1, x_2 − x_3 = 0, x_1 + x_2 = 0
        // with h_0 = h_2 = 0 (variables the objective does not see: zero diagonals) and no
        // constraint regularisation. Without pivoting x_0 is a zero pivot whatever the order.
        let h = [0.0, 2.0, 0.0, 1.0];
        let rows = [
            [1.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, -1.0],
            [0.0, 1.0, 1.0, 0.0],
        ];
        let n = 7;
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..4 {
            a[i][i] = h[i];
        }
        for (r, row) in rows.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                a[4 + r][i] = v;
                a[i][4 + r] = v;
            }
        }
        let (_, colptr, rowval, vals) = csc(&a);
        // x_0 with the first constraint, x_2 with the second.
        let mut sn = Supernodal::new(n, &colptr, &rowval, &[(0, 4), (2, 5)]).unwrap();
        // Inertia (4, 3, 0): the Hessian is positive definite on the null space of the
        // constraints (x = t (1, -1, 1, 1) up to the particular solution: 2 + 1 > 0).
        assert_eq!(sn.factor(&vals), Ok(4));
        let b = [0.3, -1.0, 0.5, 2.0, 1.0, 0.0, 0.25];
        let mut x = b;
        sn.solve(&mut x);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i][j] * x[j]).sum();
            assert!((ax - b[i]).abs() < 1e-12, "row {i}: {ax} vs {}", b[i]);
        }
        // The same matrix without pairs meets a zero pivot.
        let mut plain = Supernodal::new(n, &colptr, &rowval, &[]).unwrap();
        assert!(plain.factor(&vals).is_err());
        // With a large diagonal the pairs fall back to 1 × 1 pivots, the same inertia.
        let mut big = vals.clone();
        for c in [0usize, 2] {
            big[colptr[c + 1] - 1] = 10.0;
        }
        assert_eq!(sn.factor(&big), plain.factor(&big));
        // A pair whose entry is structurally zero is rejected.
        assert!(Supernodal::new(n, &colptr, &rowval, &[(0, 5)]).is_none());
    }

    #[test]
    fn paired_random_matrices_solve_and_count_inertia() {
        // Primal variables 0..10 have no Hessian entry at all (zero diagonal, no coupling), so
        // only their pairing with a constraint row they enter lets the factorisation through;
        // many of them are leaves of the elimination tree (the packed update path), some of
        // the fronts get 2 × 2 pivots.
        let mut checked = 0;
        for seed in 1..6 {
            let (n1, n2) = (80, 50);
            let (n, colptr, rowval, mut vals) = random_kkt(n1, n2, seed);
            let mut dense = vec![vec![0.0; n]; n];
            let mut pairs = Vec::new();
            let mut taken = vec![false; n];
            for c in 0..n {
                for p in colptr[c]..colptr[c + 1] {
                    let r = rowval[p];
                    if (r < 10 && c < n1) || (c < 10 && r < n1) {
                        vals[p] = 0.0;
                    }
                    if r < 10 && c >= n1 && !taken[r] && !taken[c] {
                        pairs.push((r, c));
                        taken[r] = true;
                        taken[c] = true;
                    }
                    dense[r][c] = vals[p];
                    dense[c][r] = vals[p];
                }
            }
            assert!(pairs.len() >= 5, "seed {seed}: {} pairs", pairs.len());
            let mut sn = Supernodal::new(n, &colptr, &rowval, &pairs).unwrap();
            // The unpaired variables in 0..10 enter no row: singular, a zero pivot.
            let paired = pairs.len();
            let r = sn.factor(&vals);
            if paired < 10 {
                assert!(r.is_err(), "seed {seed}");
                continue;
            }
            // H + Jᵀ D⁻¹ J is positive definite: n1 positive pivots.
            assert_eq!(r, Ok(n1), "seed {seed}");
            assert!(sn.offdiag().iter().any(|&e| e != 0.0));
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.61).cos()).collect();
            let mut x = b.clone();
            sn.solve(&mut x);
            for i in 0..n {
                let ax: f64 = (0..n).map(|j| dense[i][j] * x[j]).sum();
                assert!(
                    (ax - b[i]).abs() < 1e-10,
                    "seed {seed} row {i}: {}",
                    ax - b[i]
                );
            }
            checked += 1;
        }
        assert!(checked >= 3, "{checked} matrices fully paired");
    }

    #[test]
    fn one_column_leaves_take_their_short_path() {
        // A chain of 30 variables (tridiagonal, positive definite) and 40 rows of three
        // variables each with negative diagonals, as the trot's inequality rows after the
        // slacks are condensed: the rows are leaves of one column.
        let (n1, n2) = (30, 40);
        let n = n1 + n2;
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n1 {
            a[i][i] = 3.0 + (i as f64 * 0.7).sin();
            if i + 1 < n1 {
                (a[i][i + 1], a[i + 1][i]) = (-0.4, -0.4);
            }
        }
        for r in 0..n2 {
            let row = n1 + r;
            a[row][row] = -0.2 - 0.01 * r as f64;
            for (q, v) in [(0, 1.0), (7, -0.5), (13, 0.25)] {
                let c = (r * 3 + q) % n1;
                a[row][c] = v;
                a[c][row] = v;
            }
        }
        let (_, colptr, rowval, vals) = csc(&a);
        let mut sn = Supernodal::new(n, &colptr, &rowval, &[]).unwrap();
        let leaves = sn.simple_leaf.iter().filter(|&&b| b).count();
        assert!(leaves >= n2 / 2, "{leaves} one-column leaves");
        let mut up = Ldl::new(n, &colptr, &rowval, &vals).unwrap();
        assert_eq!(sn.factor(&vals), Ok(n1));
        assert_eq!(up.factor(&vals), Ok(n1));
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).cos()).collect();
        let mut x = b.clone();
        sn.solve(&mut x);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i][j] * x[j]).sum();
            assert!((ax - b[i]).abs() < 1e-12, "row {i}: {ax} vs {}", b[i]);
        }
        // A zero diagonal on a leaf row is a zero pivot at that row's position.
        let leaf = (0..sn.supernodes()).find(|&s| sn.simple_leaf[s]).unwrap();
        let pos = sn.start[leaf];
        let row = sn.perm[pos];
        let mut zero = vals.clone();
        zero[colptr[row + 1] - 1] = 0.0;
        assert_eq!(sn.factor(&zero), Err(ZeroPivot(pos)));
    }

    #[test]
    fn a_zero_pivot_is_reported() {
        let (colptr, rowval) = (vec![0, 1, 3], vec![0, 0, 1]);
        let mut sn = Supernodal::new(2, &colptr, &rowval, &[]).unwrap();
        assert!(sn.factor(&[0.0, 1.0, 0.0]).is_err());
        assert_eq!(sn.factor(&[1e-3, 1.0, -1e-3]), Ok(1));
    }
}
