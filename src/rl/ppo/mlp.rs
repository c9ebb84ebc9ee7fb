//! A fused forward and backward pass for the small tanh MLPs of SB3's `MlpPolicy`.
//!
//! At these sizes (64-unit layers, minibatches of 64 to 256) a framework's per-op overhead costs
//! more than the arithmetic, so training runs through this hand-written pass over one flat
//! parameter vector, in loops the compiler vectorises (for AVX2/AVX-512 where the CPU has them). candle remains the
//! model's reference: a test checks these gradients against candle's autograd
//! (`policy::tests`), and candle tensors are what the model saves and loads.
//!
//! Layout: a layer's weight is `[n_out, n_in]` row-major (PyTorch's `nn.Linear.weight`), its bias
//! `[n_out]`; activations are `[batch, n]` row-major.

use multiversion::multiversion;
use multiversion::target::selected_target;

/// One `nn.Linear` inside the flat parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dense {
    /// Offset of the weight `[n_out, n_in]`.
    pub w: usize,
    /// Offset of the bias `[n_out]`.
    pub b: usize,
    pub n_in: usize,
    pub n_out: usize,
}

impl Dense {
    /// Whether `batch` rows go through the `gemm` crate: a minibatch through a layer wide on both
    /// sides (the 64 × 64 hidden layer). The first layer (one input per observation number) and the
    /// heads (1 or 2 outputs) are too thin for its packing to pay; the loops take them.
    fn through_gemm(&self, batch: usize) -> bool {
        batch >= GEMM_BATCH && self.n_in >= NARROW && self.n_out >= NARROW
    }
}

/// `Linear → tanh → … → Linear`: tanh after every layer but the last.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mlp {
    pub layers: Vec<Dense>,
}

/// The activations of one forward pass, kept for the backward pass. Reused across calls so that
/// the training loop allocates nothing per minibatch.
#[derive(Clone, Debug, Default)]
pub struct Tape {
    batch: usize,
    /// `outs[l]`: output of layer `l` (after tanh for hidden layers), `[batch, n_out]`.
    outs: Vec<Vec<f32>>,
    delta: Vec<f32>,
    delta_in: Vec<f32>,
    scratch: Vec<f32>,
    /// Wᵀ of a minibatch's first layer.
    wt: Vec<f32>,
}

impl Tape {
    /// The network's output of the last forward pass, `[batch, n_out]`.
    pub fn output(&self) -> &[f32] {
        self.outs.last().map(Vec::as_slice).unwrap_or(&[])
    }
}

/// `out = init + Σ_k coefs[k·stride] · rows[k]`, with `rows` the consecutive `n`-long rows of a
/// matrix. Every layer's products reduce to this; with `n` known at compile time (the 64-unit
/// hidden layers) the accumulator stays in vector registers.
#[inline(always)]
fn combine<const FMA: bool>(
    n: usize,
    out: &mut [f32],
    init: Option<&[f32]>,
    coefs: &[f32],
    stride: usize,
    rows: &[f32],
) {
    #[inline(always)]
    fn fixed<const N: usize, const FMA: bool>(
        out: &mut [f32],
        init: Option<&[f32]>,
        coefs: &[f32],
        stride: usize,
        rows: &[f32],
    ) {
        let mut acc = [0.0f32; N];
        if let Some(b) = init {
            acc.copy_from_slice(b);
        }
        for (k, row) in rows.chunks_exact(N).enumerate() {
            let c = coefs[k * stride];
            let row: &[f32; N] = row.try_into().expect("rows of N");
            for j in 0..N {
                acc[j] = madd::<FMA>(c, row[j], acc[j]);
            }
        }
        out.copy_from_slice(&acc);
    }
    match n {
        64 => fixed::<64, FMA>(out, init, coefs, stride, rows),
        _ => {
            match init {
                Some(b) => out.copy_from_slice(b),
                None => out.fill(0.0),
            }
            for (k, row) in rows.chunks_exact(n).enumerate() {
                let c = coefs[k * stride];
                for (o, r) in out.iter_mut().zip(row) {
                    *o = madd::<FMA>(c, *r, *o);
                }
            }
        }
    }
}

/// `out[r, :] = act(b + Σ_i x[r, i] · Wᵀ[i, :])` for every row `r`, with `wt` = Wᵀ (`[n_in, n_out]`).
/// `multiversion` compiles the kernels for AVX2/AVX-512 too and picks the best at run time.
/// Narrow layers (the heads: 1 or 2 outputs) are computed as dot products with `w` instead, so
/// that the accumulator is the long side.
#[multiversion(targets = "simd")]
#[allow(clippy::too_many_arguments)]
fn dense_forward(x: &[f32], w: &[f32], wt: &[f32], b: &[f32], n_in: usize, n_out: usize, out: &mut [f32], tanh: bool) {
    const FMA: bool = selected_target!().supports_feature_str("fma");
    for (xr, or) in x.chunks_exact(n_in).zip(out.chunks_exact_mut(n_out)) {
        if n_out < NARROW {
            for ((o, wrow), bias) in or.iter_mut().zip(w.chunks_exact(n_in)).zip(b) {
                *o = bias + dot(xr, wrow);
            }
        } else {
            combine::<FMA>(n_out, or, Some(b), xr, 1, wt);
        }
        if tanh {
            tanh_in_place(or);
        }
    }
}

#[inline(always)]
fn tanh_in_place(xs: &mut [f32]) {
    for x in xs {
        *x = fast_tanh(*x);
    }
}

/// Batches at least this large (minibatches) go through the `gemm` crate's packed, register-blocked
/// kernels where a layer is wide on both sides ([`Dense::through_gemm`]); smaller ones (a rollout's
/// one observation per env) through the loops above, where packing the operands would cost more
/// than it saves.
pub const GEMM_BATCH: usize = 32;

/// A matrix inside a slice: element `(i, j)` is `data[i·rs + j·cs]`.
#[derive(Clone, Copy)]
struct View<'a> {
    data: &'a [f32],
    rs: usize,
    cs: usize,
}

impl View<'_> {
    fn covers(&self, rows: usize, cols: usize) -> bool {
        rows == 0 || cols == 0 || (rows - 1) * self.rs + (cols - 1) * self.cs < self.data.len()
    }
}

/// `dst = lhs · rhs` (`+ dst` if `accumulate`), with `lhs` `[m, k]`, `rhs` `[k, n]` and `dst`
/// row-major `[m, n]`, on this thread.
fn matmul(m: usize, n: usize, k: usize, dst: &mut [f32], accumulate: bool, lhs: View<'_>, rhs: View<'_>) {
    assert!(dst.len() >= m * n && lhs.covers(m, k) && rhs.covers(k, n));
    // SAFETY: the assert keeps every element gemm reads or writes inside its slice, and `dst` is
    // borrowed mutably, so it aliases neither operand.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            lhs.data.as_ptr(),
            lhs.cs as isize,
            lhs.rs as isize,
            rhs.data.as_ptr(),
            rhs.cs as isize,
            rhs.rs as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// [`dense_forward`] for a minibatch: `out = act(x · Wᵀ + b)`, read from `w` in place.
#[multiversion(targets = "simd")]
#[allow(clippy::too_many_arguments)]
fn dense_forward_batch(x: &[f32], w: &[f32], b: &[f32], n_in: usize, n_out: usize, out: &mut [f32], tanh: bool) {
    let batch = x.len() / n_in;
    for row in out.chunks_exact_mut(n_out) {
        row.copy_from_slice(b);
    }
    let x = View {
        data: x,
        rs: n_in,
        cs: 1,
    };
    let wt = View {
        data: w,
        rs: 1,
        cs: n_in,
    };
    matmul(batch, n_out, n_in, out, true, x, wt);
    if tanh {
        tanh_in_place(out);
    }
}

/// [`dense_grad_params`] for a minibatch: `dW = deltaᵀ · x`, `db` the column sums of `delta`.
#[multiversion(targets = "simd")]
fn dense_grad_params_batch(x: &[f32], delta: &[f32], n_in: usize, n_out: usize, dw: &mut [f32], db: &mut [f32]) {
    let batch = x.len() / n_in;
    let delta_t = View {
        data: delta,
        rs: 1,
        cs: n_out,
    };
    matmul(
        n_out,
        n_in,
        batch,
        dw,
        false,
        delta_t,
        View {
            data: x,
            rs: n_in,
            cs: 1,
        },
    );
    bias_grad(delta, db);
}

/// [`dense_grad_input`] for a minibatch: `dx = (delta · W) ⊙ (1 − h²)`.
#[multiversion(targets = "simd")]
fn dense_grad_input_batch(delta: &[f32], w: &[f32], h: &[f32], n_in: usize, n_out: usize, dx: &mut [f32]) {
    let batch = delta.len() / n_out;
    let delta = View {
        data: delta,
        rs: n_out,
        cs: 1,
    };
    matmul(
        batch,
        n_in,
        n_out,
        dx,
        false,
        delta,
        View {
            data: w,
            rs: n_in,
            cs: 1,
        },
    );
    times_tanh_derivative(dx, h);
}

/// `dw[o, :] = Σ_r delta[r, o] · x[r, :]` and `db[o] = Σ_r delta[r, o]`. A layer with few inputs
/// (the first: one per observation) is computed as `dwᵀ[i, :] = Σ_r x[r, i] · delta[r, :]` in
/// `scratch` and transposed, so that the accumulator is again the long side.
#[multiversion(targets = "simd")]
#[allow(clippy::too_many_arguments)]
fn dense_grad_params(
    x: &[f32],
    delta: &[f32],
    n_in: usize,
    n_out: usize,
    dw: &mut [f32],
    db: &mut [f32],
    scratch: &mut Vec<f32>,
) {
    const FMA: bool = selected_target!().supports_feature_str("fma");
    if n_in < NARROW && n_out >= NARROW {
        scratch.resize(n_in * n_out, 0.0);
        for (i, row) in scratch.chunks_exact_mut(n_out).enumerate() {
            combine::<FMA>(n_out, row, None, &x[i..], n_in, delta);
        }
        transpose(scratch, n_in, n_out, dw);
    } else {
        for (o, dwrow) in dw.chunks_exact_mut(n_in).enumerate() {
            combine::<FMA>(n_in, dwrow, None, &delta[o..], n_out, x);
        }
    }
    bias_grad(delta, db);
}

/// `db[o] = Σ_r delta[r, o]`.
#[inline(always)]
fn bias_grad(delta: &[f32], db: &mut [f32]) {
    db.fill(0.0);
    for dr in delta.chunks_exact(db.len()) {
        for (g, d) in db.iter_mut().zip(dr) {
            *g += d;
        }
    }
}

/// `dx[r, :] = (Σ_o delta[r, o] · W[o, :]) ⊙ (1 − h[r, :]²)`: back through the layer and the tanh
/// that produced its input `h`.
#[multiversion(targets = "simd")]
fn dense_grad_input(delta: &[f32], w: &[f32], h: &[f32], n_in: usize, n_out: usize, dx: &mut [f32]) {
    const FMA: bool = selected_target!().supports_feature_str("fma");
    for ((dr, hr), xr) in delta
        .chunks_exact(n_out)
        .zip(h.chunks_exact(n_in))
        .zip(dx.chunks_exact_mut(n_in))
    {
        combine::<FMA>(n_in, xr, None, dr, 1, w);
        times_tanh_derivative(xr, hr);
    }
}

/// `dx ⊙= 1 − h²`: back through the tanh whose output is `h`.
#[inline(always)]
fn times_tanh_derivative(dx: &mut [f32], h: &[f32]) {
    for (x, hv) in dx.iter_mut().zip(h) {
        *x *= 1.0 - hv * hv;
    }
}

/// `a·b + c`, fused where the CPU has FMA (in the clones compiled for it) and plain otherwise:
/// `mul_add` without FMA hardware is a slow library call.
#[inline(always)]
fn madd<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Layers narrower than this are handled by their long side (see `dense_forward`).
const NARROW: usize = 16;

/// `Σ a[i]·b[i]` with 16 independent lanes, which the compiler vectorises.
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 16];
    let (ca, cb) = (a.chunks_exact(16), b.chunks_exact(16));
    let tail: f32 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for j in 0..16 {
            acc[j] += x[j] * y[j];
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// `dst[c, r] = src[r, c]` for a `rows × cols` row-major `src`.
fn transpose(src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) {
    for r in 0..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

/// `tanh`, as a rational minimax approximation (the form Eigen uses for `float`), accurate to
/// within 5e-7 (a few ulp) and branch-free so that loops over it vectorise; `f32::tanh` would cost more than
/// the matrix products here.
#[inline(always)]
pub fn fast_tanh(x: f32) -> f32 {
    const CLAMP: f32 = 7.905_311;
    const A1: f32 = 4.893_524_5e-3;
    const A3: f32 = 6.372_619_3e-4;
    const A5: f32 = 1.485_722_4e-5;
    const A7: f32 = 5.122_297e-8;
    const A9: f32 = -8.604_672e-11;
    const A11: f32 = 2.000_188e-13;
    const A13: f32 = -2.760_768_5e-16;
    const B0: f32 = 4.893_525e-3;
    const B2: f32 = 2.268_434_6e-3;
    const B4: f32 = 1.185_347e-4;
    const B6: f32 = 1.198_258_4e-6;
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    // Plain multiply-add: `mul_add` becomes a libm call on targets built without FMA.
    let mut p = x2 * A13 + A11;
    p = x2 * p + A9;
    p = x2 * p + A7;
    p = x2 * p + A5;
    p = x2 * p + A3;
    p = x2 * p + A1;
    p *= x;
    let mut q = x2 * B6 + B4;
    q = x2 * q + B2;
    q = x2 * q + B0;
    p / q
}

impl Mlp {
    /// Builds the layers `sizes[0] → sizes[1] → … → sizes[last]` starting at `offset` in the
    /// parameter vector; returns the MLP and the offset after it.
    pub fn new(sizes: &[usize], mut offset: usize) -> (Mlp, usize) {
        let mut layers = Vec::new();
        for w in sizes.windows(2) {
            let (n_in, n_out) = (w[0], w[1]);
            let layer = Dense {
                w: offset,
                b: offset + n_in * n_out,
                n_in,
                n_out,
            };
            offset = layer.b + n_out;
            layers.push(layer);
        }
        (Mlp { layers }, offset)
    }

    pub fn n_in(&self) -> usize {
        self.layers[0].n_in
    }

    pub fn n_out(&self) -> usize {
        self.layers.last().expect("an MLP has layers").n_out
    }

    /// Writes Wᵀ of every layer [`dense_forward`] multiplies through it (those at least
    /// [`NARROW`] wide) into `packed`, one after the other: what [`Mlp::forward`] reads for a small
    /// batch. Done once per parameter change, not per forward: a rollout's forward is of one
    /// observation per env, where transposing the weights would cost as much as multiplying by them.
    pub fn pack(&self, params: &[f32], packed: &mut Vec<f32>) {
        packed.clear();
        for layer in self.layers.iter().filter(|l| l.n_out >= NARROW) {
            let start = packed.len();
            packed.resize(start + layer.n_in * layer.n_out, 0.0);
            let w = &params[layer.w..layer.w + layer.n_in * layer.n_out];
            transpose(w, layer.n_out, layer.n_in, &mut packed[start..]);
        }
    }

    /// Runs `x` (`[batch, n_in]`) through the network, keeping activations in `tape`. `packed` is
    /// what [`Mlp::pack`] wrote for these `params` (read only below [`GEMM_BATCH`] rows).
    pub fn forward<'t>(
        &self,
        params: &[f32],
        packed: &[f32],
        x: &[f32],
        batch: usize,
        tape: &'t mut Tape,
    ) -> &'t [f32] {
        debug_assert_eq!(x.len(), batch * self.n_in());
        tape.batch = batch;
        tape.outs.resize_with(self.layers.len(), Vec::new);
        let last = self.layers.len() - 1;
        let mut packed = packed;
        for (l, layer) in self.layers.iter().enumerate() {
            let (before, rest) = tape.outs.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &before[l - 1] };
            let out = &mut rest[0];
            out.resize(batch * layer.n_out, 0.0);
            let w = &params[layer.w..layer.w + layer.n_in * layer.n_out];
            let b = &params[layer.b..layer.b + layer.n_out];
            if layer.through_gemm(batch) {
                dense_forward_batch(input, w, b, layer.n_in, layer.n_out, out, l != last);
                continue;
            }
            let wt: &[f32] = if layer.n_out < NARROW {
                &[]
            } else if batch < GEMM_BATCH {
                let (wt, others) = packed.split_at(layer.n_in * layer.n_out);
                packed = others;
                wt
            } else {
                // A minibatch through a layer with few inputs (the first): Wᵀ is small, and made here.
                tape.wt.resize(layer.n_in * layer.n_out, 0.0);
                transpose(w, layer.n_out, layer.n_in, &mut tape.wt);
                &tape.wt
            };
            dense_forward(input, w, wt, b, layer.n_in, layer.n_out, out, l != last);
        }
        tape.output()
    }

    /// Back-propagates `d_out` (∂loss/∂output, `[batch, n_out]`) through the last forward pass
    /// on `x`, writing ∂loss/∂θ of this network's parameters into `grads` (same layout as
    /// `params`; other entries are left alone).
    pub fn backward(&self, params: &[f32], x: &[f32], tape: &mut Tape, d_out: &[f32], grads: &mut [f32]) {
        let batch = tape.batch;
        tape.delta.clear();
        tape.delta.extend_from_slice(d_out);
        for l in (0..self.layers.len()).rev() {
            let layer = self.layers[l];
            let input: &[f32] = if l == 0 { x } else { &tape.outs[l - 1] };
            let (dw, rest) = grads[layer.w..].split_at_mut(layer.n_in * layer.n_out);
            debug_assert_eq!(layer.b, layer.w + layer.n_in * layer.n_out);
            let db = &mut rest[..layer.n_out];
            if layer.through_gemm(batch) {
                dense_grad_params_batch(input, &tape.delta, layer.n_in, layer.n_out, dw, db);
            } else {
                dense_grad_params(input, &tape.delta, layer.n_in, layer.n_out, dw, db, &mut tape.scratch);
            }
            if l == 0 {
                break;
            }
            tape.delta_in.resize(batch * layer.n_in, 0.0);
            let w = &params[layer.w..layer.w + layer.n_in * layer.n_out];
            if layer.through_gemm(batch) {
                dense_grad_input_batch(&tape.delta, w, input, layer.n_in, layer.n_out, &mut tape.delta_in);
            } else {
                dense_grad_input(&tape.delta, w, input, layer.n_in, layer.n_out, &mut tape.delta_in);
            }
            std::mem::swap(&mut tape.delta, &mut tape.delta_in);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_tanh_matches_std_tanh() {
        let mut worst = 0.0f32;
        for i in -200_000..=200_000 {
            let x = i as f32 * 1e-4;
            worst = worst.max((fast_tanh(x) - x.tanh()).abs());
        }
        assert!(worst < 5e-7, "max error {worst}");
        assert_eq!(fast_tanh(100.0), fast_tanh(7.905_311));
        assert!((fast_tanh(100.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn forward_matches_a_plain_loop() {
        let (mlp, n) = Mlp::new(&[3, 4, 2], 0);
        let params: Vec<f32> = (0..n).map(|i| ((i * 7919) % 13) as f32 / 13.0 - 0.5).collect();
        let x = [0.1, -0.2, 0.3, 1.0, 0.5, -0.5];
        let mut tape = Tape::default();
        let mut packed = Vec::new();
        mlp.pack(&params, &mut packed);
        let out = mlp.forward(&params, &packed, &x, 2, &mut tape).to_vec();
        for r in 0..2 {
            let xr = &x[r * 3..r * 3 + 3];
            let l0 = mlp.layers[0];
            let h: Vec<f32> = (0..4)
                .map(|j| {
                    let z: f32 = (0..3).map(|i| params[l0.w + j * 3 + i] * xr[i]).sum::<f32>() + params[l0.b + j];
                    z.tanh()
                })
                .collect();
            let l1 = mlp.layers[1];
            for k in 0..2 {
                let z: f32 = (0..4).map(|j| params[l1.w + k * 4 + j] * h[j]).sum::<f32>() + params[l1.b + k];
                assert!((out[r * 2 + k] - z).abs() < 1e-5);
            }
        }
    }
}
