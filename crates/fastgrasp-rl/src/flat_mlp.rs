//! The actor-critic's MLPs on flat row-major `f32` buffers with hand-derived backward passes
//! (`gemm` kernels, no autodiff graph): the PPO update's hot path (`crate::ppo`).
//!
//! A layer computes `y = x·W + b` with `W` stored `[input, output]` row-major, like burn's
//! `Linear`; hidden layers apply the activation. The backward pass needs only each layer's
//! input (the previous layer's activation output): ELU′ = 1 above 0 and `h + 1` below,
//! ReLU′ = `h > 0`, tanh′ = `1 − h²`.

use crate::actor_critic::Mlp;
use crate::config::Activation;

/// `c[m×n] = a·b` (or `c += a·b` with `accumulate`), all row-major; `ta`/`tb` read `a`/`b`
/// transposed (`a` stored `[k, m]`, `b` stored `[n, k]`). Single-threaded: the result does
/// not depend on any thread count.
#[allow(clippy::too_many_arguments)]
pub fn matmul(
    c: &mut [f32],
    a: &[f32],
    b: &[f32],
    m: usize,
    k: usize,
    n: usize,
    ta: bool,
    tb: bool,
    accumulate: bool,
) {
    assert!(
        c.len() >= m * n && a.len() >= m * k && b.len() >= k * n,
        "matmul sizes"
    );
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            c[..m * n].fill(0.0);
        }
        return;
    }
    // (row stride, column stride) of each operand as read.
    let (a_rs, a_cs) = if ta { (1, m as isize) } else { (k as isize, 1) };
    let (b_rs, b_cs) = if tb { (1, k as isize) } else { (n as isize, 1) };
    // SAFETY: the asserts above bound every index the strides reach inside the slices;
    // `c` does not alias `a` or `b` (a `&mut` and two `&` borrows).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.as_ptr(),
            a_cs,
            a_rs,
            b.as_ptr(),
            b_cs,
            b_rs,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// An MLP's weights as flat buffers. # Shapes: `w[l]` [dims[l], dims[l+1]], `b[l]` [dims[l+1]].
#[derive(Debug, Clone, PartialEq)]
pub struct FlatMlp {
    pub dims: Vec<usize>,
    pub w: Vec<Vec<f32>>,
    pub b: Vec<Vec<f32>>,
    pub activation: Activation,
}

/// Gradients of an MLP's weights, same shapes as [`FlatMlp`]'s.
#[derive(Debug, Clone, PartialEq)]
pub struct MlpGrads {
    pub w: Vec<Vec<f32>>,
    pub b: Vec<Vec<f32>>,
}

/// What the forward pass keeps for the backward one: each layer's input (`inputs[0]` is the
/// network input) and the output. # Shapes: `inputs[l]` [rows, dims[l]], `out` [rows, dims[L]].
#[derive(Debug, Clone, Default)]
pub struct Tape {
    pub rows: usize,
    pub inputs: Vec<Vec<f32>>,
    pub out: Vec<f32>,
}

impl FlatMlp {
    /// The weights of a burn [`Mlp`] (copied).
    pub fn from_mlp(mlp: &Mlp) -> Self {
        let mut dims = Vec::new();
        let (mut w, mut b) = (Vec::new(), Vec::new());
        for layer in mlp.layers() {
            let [input, output] = layer.weight.val().dims();
            if dims.is_empty() {
                dims.push(input);
            }
            dims.push(output);
            w.push(
                layer
                    .weight
                    .val()
                    .into_data()
                    .try_to_vec::<f32>()
                    .expect("f32 weight"),
            );
            b.push(match &layer.bias {
                Some(bias) => bias
                    .val()
                    .into_data()
                    .try_to_vec::<f32>()
                    .expect("f32 bias"),
                None => vec![0.0; output],
            });
        }
        FlatMlp {
            dims,
            w,
            b,
            activation: mlp.activation(),
        }
    }

    /// Number of layers.
    pub fn depth(&self) -> usize {
        self.w.len()
    }

    /// Zero gradients of this network's shapes.
    pub fn zero_grads(&self) -> MlpGrads {
        MlpGrads {
            w: self.w.iter().map(|w| vec![0.0; w.len()]).collect(),
            b: self.b.iter().map(|b| vec![0.0; b.len()]).collect(),
        }
    }

    /// Forward pass of `rows` inputs `x` [rows, dims[0]], recording the tape.
    pub fn forward(&self, x: &[f32], rows: usize, tape: &mut Tape) {
        let depth = self.depth();
        assert_eq!(x.len(), rows * self.dims[0], "input size");
        tape.rows = rows;
        tape.inputs.resize_with(depth, Vec::new);
        tape.inputs[0].clear();
        tape.inputs[0].extend_from_slice(x);
        for l in 0..depth {
            let (i, o) = (self.dims[l], self.dims[l + 1]);
            let mut y = std::mem::take(if l + 1 < depth {
                &mut tape.inputs[l + 1]
            } else {
                &mut tape.out
            });
            y.clear();
            // y = broadcast(b), then y += x·W.
            for _ in 0..rows {
                y.extend_from_slice(&self.b[l]);
            }
            matmul(
                &mut y,
                &tape.inputs[l],
                &self.w[l],
                rows,
                i,
                o,
                false,
                false,
                true,
            );
            if l + 1 < depth {
                activate(self.activation, &mut y);
                tape.inputs[l + 1] = y;
            } else {
                tape.out = y;
            }
        }
    }

    /// Backward pass: `d_out` [rows, dims[L]] = ∂loss/∂output of the forward pass on `tape`;
    /// adds ∂loss/∂W and ∂loss/∂b into `grads`. `d_out` is used as scratch.
    pub fn backward(&self, tape: &Tape, d_out: &mut Vec<f32>, grads: &mut MlpGrads) {
        let rows = tape.rows;
        let mut d = std::mem::take(d_out);
        let mut dx = Vec::new();
        for l in (0..self.depth()).rev() {
            let (i, o) = (self.dims[l], self.dims[l + 1]);
            debug_assert_eq!(d.len(), rows * o);
            // dW += xᵀ·d, db += Σ_rows d.
            matmul(
                &mut grads.w[l],
                &tape.inputs[l],
                &d,
                i,
                rows,
                o,
                true,
                false,
                true,
            );
            let db = &mut grads.b[l];
            for row in d.chunks_exact(o) {
                for (g, v) in db.iter_mut().zip(row) {
                    *g += v;
                }
            }
            if l > 0 {
                // dx = d·Wᵀ, then through the activation of layer l − 1's output.
                dx.resize(rows * i, 0.0);
                matmul(&mut dx, &d, &self.w[l], rows, o, i, false, true, false);
                activation_backward(self.activation, &tape.inputs[l], &mut dx);
                std::mem::swap(&mut d, &mut dx);
            }
        }
        *d_out = d;
    }
}

/// The whole [`ActorCritic`](crate::ActorCritic) on flat buffers: both MLPs, the log-std
/// parameter θ (log σ = θ · `log_std_scale`) and the fixed residual pass-through.
#[derive(Debug, Clone)]
pub struct FlatActorCritic {
    pub actor: FlatMlp,
    pub critic: FlatMlp,
    /// θ. # Shapes: [act_dim].
    pub log_std_param: Vec<f32>,
    pub log_std_scale: f32,
    pub residual: Vec<crate::ResidualAffine>,
}

/// Gradients of the parameters of a [`FlatActorCritic`]; a part with `None` gets no
/// gradient at all (its Adam state does not advance: the critic-only warm-up, the separate
/// actor and critic steps of behaviour cloning).
#[derive(Debug, Clone, Default)]
pub struct ActorCriticGrads {
    pub actor: Option<MlpGrads>,
    pub critic: Option<MlpGrads>,
    /// ∂loss/∂θ. # Shapes: [act_dim].
    pub log_std: Option<Vec<f32>>,
}

impl FlatActorCritic {
    /// Copy the weights of `model`.
    pub fn from_model(model: &crate::ActorCritic) -> Self {
        FlatActorCritic {
            actor: FlatMlp::from_mlp(&model.actor),
            critic: FlatMlp::from_mlp(&model.critic),
            log_std_param: model
                .log_std
                .val()
                .into_data()
                .try_to_vec::<f32>()
                .expect("f32 log-std"),
            log_std_scale: model.log_std_scale,
            residual: model.residual.clone(),
        }
    }

    /// log σ (as [`ActorCritic::log_std`](crate::ActorCritic::log_std) computes it).
    pub fn log_std(&self) -> Vec<f32> {
        if self.log_std_scale == 1.0 {
            self.log_std_param.clone()
        } else {
            self.log_std_param
                .iter()
                .map(|t| t * self.log_std_scale)
                .collect()
        }
    }

    /// Action means of `rows` observations `obs` [rows, obs_dim]: the actor's output (left in
    /// `tape.out`) plus the residual pass-through. # Shapes: → [rows, act_dim].
    pub fn action_mean(&self, obs: &[f32], rows: usize, tape: &mut Tape) -> Vec<f32> {
        self.actor.forward(obs, rows, tape);
        let mut mean = tape.out.clone();
        if !self.residual.is_empty() {
            let (d, a) = (self.actor.dims[0], *self.actor.dims.last().expect("layers"));
            for (x, m) in obs.chunks_exact(d).zip(mean.chunks_exact_mut(a)) {
                for t in &self.residual {
                    m[t.action] += t.w * x[t.obs] + t.b;
                }
            }
        }
        mean
    }

    /// State values of `rows` critic observations [rows, critic_obs_dim]. # Shapes: → [rows].
    pub fn value(&self, critic_obs: &[f32], rows: usize, tape: &mut Tape) -> Vec<f32> {
        self.critic.forward(critic_obs, rows, tape);
        tape.out.clone()
    }
}

impl ActorCriticGrads {
    /// Global L2 norm over every gradient present (PyTorch `clip_grad_norm_`'s norm).
    pub fn norm(&self) -> f64 {
        let sq = |v: &[f32]| v.iter().map(|&g| g as f64 * g as f64).sum::<f64>();
        let mlp = |g: &MlpGrads| g.w.iter().chain(&g.b).map(|v| sq(v)).sum::<f64>();
        let total = self.actor.as_ref().map_or(0.0, mlp)
            + self.critic.as_ref().map_or(0.0, mlp)
            + self.log_std.as_deref().map_or(0.0, sq);
        total.sqrt()
    }

    /// Clip to a global norm of at most `max_norm` (`max_norm ≤ 0`: only measure), scaling
    /// every gradient by `max_norm / (norm + 1e-6)`; returns the norm before clipping.
    pub fn clip(&mut self, max_norm: f64) -> f64 {
        let norm = self.norm();
        let coef = max_norm / (norm + 1e-6);
        if max_norm > 0.0 && coef < 1.0 {
            let c = coef as f32;
            let scale = |v: &mut Vec<f32>| v.iter_mut().for_each(|g| *g *= c);
            for g in [self.actor.as_mut(), self.critic.as_mut()]
                .into_iter()
                .flatten()
            {
                g.w.iter_mut().chain(g.b.iter_mut()).for_each(scale);
            }
            if let Some(l) = self.log_std.as_mut() {
                scale(l);
            }
        }
        norm
    }

    /// Clip to `max_norm` ([`clip`](Self::clip)), then one step of `optim` at rate `lr` on
    /// `model`; returns the updated model and the norm before clipping. `device` is the plain
    /// device under the model's autodiff one.
    pub fn step(
        mut self,
        model: crate::ActorCritic,
        optim: &mut burn::optim::ModuleOptimizer,
        lr: f64,
        max_norm: f64,
        device: &burn::tensor::Device,
    ) -> (crate::ActorCritic, f64) {
        let norm = self.clip(max_norm);
        let params = self.into_params(&model, device);
        (optim.step(lr, model, params), norm)
    }

    /// The gradients as burn's `GradientsParams` for `model`'s parameters, on `device`
    /// (the plain device under the autodiff one).
    pub fn into_params(
        self,
        model: &crate::ActorCritic,
        device: &burn::tensor::Device,
    ) -> burn::optim::GradientsParams {
        use burn::tensor::{Tensor, TensorData};
        let mut out = burn::optim::GradientsParams::new();
        let mut put = |mlp: &Mlp, g: MlpGrads| {
            for ((layer, w), b) in mlp.layers().iter().zip(g.w).zip(g.b) {
                let shape = layer.weight.val().dims();
                out.register::<2>(
                    layer.weight.id,
                    Tensor::from_data(TensorData::new(w, shape), device),
                );
                if let Some(bias) = &layer.bias {
                    let n = b.len();
                    out.register::<1>(bias.id, Tensor::from_data(TensorData::new(b, [n]), device));
                }
            }
        };
        if let Some(a) = self.actor {
            put(&model.actor, a);
        }
        if let Some(c) = self.critic {
            put(&model.critic, c);
        }
        if let Some(l) = self.log_std {
            let n = l.len();
            out.register::<1>(
                model.log_std.id,
                Tensor::from_data(TensorData::new(l, [n]), device),
            );
        }
        out
    }
}

/// The activation in place: the loop compiled for AVX-512 or AVX2 when the CPU has it (16 or
/// 8 lanes instead of SSE2's 4; the same operations in the same order, no fused multiply-adds,
/// so the same bits on every path).
fn activate(act: Activation, y: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU supports AVX-512F, the only feature `activate_avx512` is compiled with.
        unsafe { activate_avx512(act, y) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, the only feature `activate_avx2` is compiled with.
        unsafe { activate_avx2(act, y) };
        return;
    }
    activate_portable(act, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn activate_avx2(act: Activation, y: &mut [f32]) {
    activate_portable(act, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn activate_avx512(act: Activation, y: &mut [f32]) {
    activate_portable(act, y)
}

/// [`activation_backward`] likewise.
fn activation_backward(act: Activation, h: &[f32], d: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: as in `activate`.
        unsafe { activation_backward_avx512(act, h, d) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: as in `activate`.
        unsafe { activation_backward_avx2(act, h, d) };
        return;
    }
    activation_backward_portable(act, h, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn activation_backward_avx2(act: Activation, h: &[f32], d: &mut [f32]) {
    activation_backward_portable(act, h, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn activation_backward_avx512(act: Activation, h: &[f32], d: &mut [f32]) {
    activation_backward_portable(act, h, d)
}

/// The activation in place (branch-free loops, so they vectorise).
#[inline(always)]
fn activate_portable(act: Activation, y: &mut [f32]) {
    match act {
        Activation::Elu => {
            for v in y {
                let e = exp_nonpositive(if *v < 0.0 { *v } else { 0.0 }) - 1.0;
                // A NaN pre-activation stays NaN (as burn's masked ELU keeps it).
                *v = if *v <= 0.0 { e } else { *v };
            }
        }
        Activation::Relu => {
            for v in y {
                *v = v.max(0.0);
            }
        }
        Activation::Tanh => {
            for v in y {
                *v = v.tanh();
            }
        }
    }
}

/// `d *= act′` given the activation's output `h`.
#[inline(always)]
fn activation_backward_portable(act: Activation, h: &[f32], d: &mut [f32]) {
    match act {
        Activation::Elu => {
            for (g, &h) in d.iter_mut().zip(h) {
                *g *= if h > 0.0 { 1.0 } else { h + 1.0 };
            }
        }
        Activation::Relu => {
            for (g, &h) in d.iter_mut().zip(h) {
                *g = if h > 0.0 { *g } else { 0.0 };
            }
        }
        Activation::Tanh => {
            for (g, &h) in d.iter_mut().zip(h) {
                *g *= 1.0 - h * h;
            }
        }
    }
}

/// `eˣ` for `x ≤ 0` (within 2 ulp of `f32::exp` down to −87, where eˣ ≈ 1.6·10⁻³⁸; below
/// that, and for NaN, it returns e⁻⁸⁷; positive `x` give 1), without branches or a libm call so that a loop of it vectorises:
/// `x = n·ln 2 + r` with `|r| ≤ ln 2 / 2`, Cephes' degree-7 polynomial for `eʳ`, and `2ⁿ`
/// built in the exponent bits.
#[inline(always)]
pub fn exp_nonpositive(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // ln 2 split so that n·LN2_HI is exact for |n| ≤ 2⁹.
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    // 1.5·2²³: adding and subtracting it rounds to the nearest integer.
    const ROUND: f32 = 12_582_912.0;
    // Selects, not f32::clamp/max (whose NaN rules cost a scalar compare per element).
    let x = if x > -87.0 { x } else { -87.0 };
    let x = if x < 0.0 { x } else { 0.0 };
    let n = (x * LOG2_E + ROUND) - ROUND;
    let r = x - n * LN2_HI - n * LN2_LO;
    let mut p = 1.987_569_1e-4f32;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let er = p * r * r + r + 1.0;
    // 2ⁿ: n + 127 ∈ [1, 127] read from the low mantissa bits of n + 127 + 1.5·2²³ (integer
    // lanes, no saturating float → int cast).
    let biased = (n + (ROUND + 127.0))
        .to_bits()
        .wrapping_sub(ROUND.to_bits());
    let scale = f32::from_bits(biased << 23);
    er * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vectorisable exp agrees with libm's to 2 ulp (relative 2.4·10⁻⁷) over [−87, 0].
    #[test]
    fn exp_nonpositive_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..=870_000 {
            let x = -(i as f32) * 1e-4;
            let (got, want) = (exp_nonpositive(x) as f64, x.exp() as f64);
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 2.4e-7, "worst relative error {worst:e}");
        assert_eq!(exp_nonpositive(0.0), 1.0);
        assert!(exp_nonpositive(-1e4) >= 0.0 && exp_nonpositive(-1e4) < 2e-38);
    }
}
