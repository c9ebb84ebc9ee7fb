//! A fused forward and backward pass for the small tanh MLPs of SB3's `MlpPolicy`.
//!
//! At these sizes (64-unit layers, minibatches of 64 to 256) a framework's per-op overhead costs
//! more than the arithmetic, so training runs through this hand-written pass over one flat
//! parameter vector; the matrix products go to `matrixmultiply`'s SIMD kernels. candle remains the
//! model's reference: a test checks these gradients against candle's autograd
//! (`policy::tests`), and candle tensors are what the model saves and loads.
//!
//! Layout: a layer's weight is `[n_out, n_in]` row-major (PyTorch's `nn.Linear.weight`), its bias
//! `[n_out]`; activations are `[batch, n]` row-major.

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
}

impl Tape {
    /// The network's output of the last forward pass, `[batch, n_out]`.
    pub fn output(&self) -> &[f32] {
        self.outs.last().map(Vec::as_slice).unwrap_or(&[])
    }
}

/// `c[m×n] = a[m×k] · b[k×n]` with explicit strides (row stride, column stride) for a and b.
#[allow(clippy::too_many_arguments)]
fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    (rsa, csa): (usize, usize),
    b: &[f32],
    (rsb, csb): (usize, usize),
    c: &mut [f32],
) {
    debug_assert!(a.len() > (m - 1) * rsa + (k - 1) * csa);
    debug_assert!(b.len() > (k - 1) * rsb + (n - 1) * csb);
    debug_assert!(c.len() >= m * n);
    // SAFETY: the asserts above bound every index the kernel reads; c is m×n row-major.
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            rsa as isize,
            csa as isize,
            b.as_ptr(),
            rsb as isize,
            csb as isize,
            0.0,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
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
    const A9: f32 = -8.604_671_5e-11;
    const A11: f32 = 2.000_188e-13;
    const A13: f32 = -2.760_768_5e-16;
    const B0: f32 = 4.893_525e-3;
    const B2: f32 = 2.268_434_6e-3;
    const B4: f32 = 1.185_347e-4;
    const B6: f32 = 1.198_258_4e-6;
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let mut p = x2.mul_add(A13, A11);
    p = x2.mul_add(p, A9);
    p = x2.mul_add(p, A7);
    p = x2.mul_add(p, A5);
    p = x2.mul_add(p, A3);
    p = x2.mul_add(p, A1);
    p *= x;
    let mut q = x2.mul_add(B6, B4);
    q = x2.mul_add(q, B2);
    q = x2.mul_add(q, B0);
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

    /// Runs `x` (`[batch, n_in]`) through the network, keeping activations in `tape`.
    pub fn forward<'t>(&self, params: &[f32], x: &[f32], batch: usize, tape: &'t mut Tape) -> &'t [f32] {
        debug_assert_eq!(x.len(), batch * self.n_in());
        tape.batch = batch;
        tape.outs.resize_with(self.layers.len(), Vec::new);
        let last = self.layers.len() - 1;
        for (l, layer) in self.layers.iter().enumerate() {
            let (before, rest) = tape.outs.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &before[l - 1] };
            let out = &mut rest[0];
            out.resize(batch * layer.n_out, 0.0);
            let w = &params[layer.w..layer.w + layer.n_in * layer.n_out];
            let b = &params[layer.b..layer.b + layer.n_out];
            // out = input · Wᵀ: W is [n_out, n_in] row-major, so Wᵀ has strides (1, n_in).
            gemm(batch, layer.n_in, layer.n_out, input, (layer.n_in, 1), w, (1, layer.n_in), out);
            for row in out.chunks_exact_mut(layer.n_out) {
                if l == last {
                    row.iter_mut().zip(b).for_each(|(o, b)| *o += b);
                } else {
                    row.iter_mut().zip(b).for_each(|(o, b)| *o = fast_tanh(*o + b));
                }
            }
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
            let delta = &tape.delta;
            // dW = deltaᵀ · input: deltaᵀ is [n_out, batch] with strides (1, n_out).
            gemm(
                layer.n_out,
                batch,
                layer.n_in,
                delta,
                (1, layer.n_out),
                input,
                (layer.n_in, 1),
                &mut grads[layer.w..layer.w + layer.n_in * layer.n_out],
            );
            let db = &mut grads[layer.b..layer.b + layer.n_out];
            db.fill(0.0);
            for row in delta.chunks_exact(layer.n_out) {
                db.iter_mut().zip(row).for_each(|(g, d)| *g += d);
            }
            if l == 0 {
                break;
            }
            // delta_in = delta · W, then through tanh: ∂tanh = 1 − tanh².
            tape.delta_in.resize(batch * layer.n_in, 0.0);
            let w = &params[layer.w..layer.w + layer.n_in * layer.n_out];
            gemm(batch, layer.n_out, layer.n_in, delta, (layer.n_out, 1), w, (layer.n_in, 1), &mut tape.delta_in);
            for (d, h) in tape.delta_in.iter_mut().zip(input) {
                *d *= 1.0 - h * h;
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
        let out = mlp.forward(&params, &x, 2, &mut tape).to_vec();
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
