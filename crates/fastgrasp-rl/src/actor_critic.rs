//! Actor-critic module (rsl_rl `ActorCritic`): two MLPs and a state-independent log-std.
//!
//! The actor maps normalised observations to the mean of a diagonal Gaussian over actions;
//! its log-std is one learned vector. The critic maps (critic) observations to V(s).
//! Weights are drawn from the run's ChaCha stream with PyTorch's `nn.Linear` default
//! (U(±1/√fan_in) for weights and biases), so a seed fixes the network bit for bit.

use crate::config::{Activation, PolicyConfig};
use crate::residual::{ResidualAffine, residual_offset};
use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{relu, tanh};
use burn::tensor::{Device, Tensor, TensorData};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A multi-layer perceptron: `Linear → act → … → Linear` (no activation after the last).
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
    #[module(skip)]
    activation: Activation,
}

impl Mlp {
    /// Sizes `input → hidden… → output`, weights from `rng`.
    pub fn new(
        input: usize,
        hidden: &[usize],
        output: usize,
        activation: Activation,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Self {
        let mut dims = vec![input];
        dims.extend_from_slice(hidden);
        dims.push(output);
        let layers = dims
            .windows(2)
            .map(|w| linear(w[0], w[1], rng, device))
            .collect();
        Mlp { layers, activation }
    }

    /// Zero the last layer's weights and biases of the outputs `cols`, so those outputs start
    /// at 0 whatever the input (the residual heads start at "hold where you are").
    pub fn zero_outputs(&mut self, cols: &[usize]) {
        let Some(last) = self.layers.last_mut() else {
            return;
        };
        let device = last.weight.val().device();
        let [input, output] = last.weight.val().dims();
        let mut w = last
            .weight
            .val()
            .into_data()
            .try_to_vec::<f32>()
            .expect("f32");
        for r in 0..input {
            for &c in cols.iter().filter(|&&c| c < output) {
                w[r * output + c] = 0.0;
            }
        }
        last.weight = Param::from_data(TensorData::new(w, [input, output]), &device);
        if let Some(b) = last.bias.as_mut() {
            let mut v = b.val().into_data().try_to_vec::<f32>().expect("f32");
            for &c in cols.iter().filter(|&&c| c < output) {
                v[c] = 0.0;
            }
            *b = Param::from_data(TensorData::new(v, [output]), &device);
        }
    }

    /// The layers, input side first.
    pub fn layers(&self) -> &[Linear] {
        &self.layers
    }

    /// The activation between hidden layers.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// # Shapes: `x` [B, input] → [B, output].
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        let mut x = x;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                x = match self.activation {
                    Activation::Elu => safe_elu(x),
                    Activation::Relu => relu(x),
                    Activation::Tanh => tanh(x),
                };
            }
        }
        x
    }
}

/// ELU (α = 1): `x` where `x > 0`, else `exp(min(x, 0)) − 1`. burn's `elu` computes `exp(x)` on the
/// whole tensor and masks it: for pre-activations above ≈ 88 the masked branch overflows to
/// inf and its zero gradient times inf poisons the backward pass with NaN (seen on the
/// cart-pole critic, whose values reach ≈ 85). Here `exp` only sees non-positive inputs.
pub fn safe_elu(x: Tensor<2>) -> Tensor<2> {
    let negative = x.clone().lower_equal_elem(0.0);
    let scaled = x.clone().clamp_max(0.0).exp() - 1.0;
    x.mask_where(negative, scaled)
}

/// `nn.Linear`-style layer with weight [input, output] and bias [output] ~ U(±1/√input).
fn linear(input: usize, output: usize, rng: &mut ChaCha8Rng, device: &Device) -> Linear {
    let k = 1.0 / (input as f32).sqrt();
    let w: Vec<f32> = (0..input * output)
        .map(|_| rng.random_range(-k..k))
        .collect();
    let b: Vec<f32> = (0..output).map(|_| rng.random_range(-k..k)).collect();
    Linear {
        weight: Param::from_data(TensorData::new(w, [input, output]), device),
        bias: Some(Param::from_data(TensorData::new(b, [output]), device)),
    }
}

/// Gaussian policy and value function.
#[derive(Module, Debug)]
pub struct ActorCritic {
    pub actor: Mlp,
    pub critic: Mlp,
    /// θ = log σ / `log_std_scale` per action dimension. # Shapes: [act_dim].
    pub log_std: Param<Tensor<1>>,
    /// [`PolicyConfig::log_std_scale`] (from the config, not stored in the weights).
    #[module(skip)]
    pub log_std_scale: f32,
    /// Residual action heads in normalised-observation space (`crate::residual`; set by the
    /// runner and by checkpoint loading, empty for the plain actor).
    #[module(skip)]
    pub residual: Vec<ResidualAffine>,
}

impl ActorCritic {
    /// Build from the config; `critic_obs_dim` is the critic's input size (= `obs_dim` when
    /// the critic sees the policy observation).
    pub fn new(
        obs_dim: usize,
        critic_obs_dim: usize,
        act_dim: usize,
        cfg: &PolicyConfig,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Self {
        let mut actor = Mlp::new(
            obs_dim,
            &cfg.actor_hidden_dims,
            act_dim,
            cfg.activation,
            rng,
            device,
        );
        if cfg.zero_init_actions {
            actor.zero_outputs(&(0..act_dim).collect::<Vec<_>>());
        } else if !cfg.residual.is_empty() {
            let cols: Vec<usize> = cfg.residual.iter().map(|t| t.action).collect();
            actor.zero_outputs(&cols);
        }
        let critic = Mlp::new(
            critic_obs_dim,
            &cfg.critic_hidden_dims,
            1,
            cfg.activation,
            rng,
            device,
        );
        let scale = cfg.log_std_scale as f32;
        let log_std = vec![cfg.init_noise_std.ln() as f32 / scale; act_dim];
        ActorCritic {
            actor,
            critic,
            log_std: Param::from_data(TensorData::new(log_std, [act_dim]), device),
            log_std_scale: scale,
            residual: Vec::new(),
        }
    }

    /// Action mean: the actor's output plus the residual pass-through, if any.
    /// # Shapes: `obs` [B, obs_dim] → [B, act_dim].
    pub fn action_mean(&self, obs: Tensor<2>) -> Tensor<2> {
        if self.residual.is_empty() {
            return self.actor.forward(obs);
        }
        let out = self.actor.forward(obs.clone());
        let a = out.dims()[1];
        out + residual_offset(obs, &self.residual, a)
    }

    /// State value. # Shapes: `critic_obs` [B, critic_obs_dim] → [B].
    pub fn value(&self, critic_obs: Tensor<2>) -> Tensor<1> {
        let v = self.critic.forward(critic_obs);
        let b = v.dims()[0];
        v.reshape([b])
    }

    /// Log-std vector log σ = θ · scale. # Shapes: [act_dim].
    pub fn log_std(&self) -> Tensor<1> {
        if self.log_std_scale == 1.0 {
            self.log_std.val()
        } else {
            self.log_std.val() * self.log_std_scale
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::{SeedStream, seeded_rng};

    #[test]
    fn safe_elu_is_elu_with_finite_gradients_for_large_inputs() {
        let dev = Device::flex().autodiff();
        let x = Tensor::<2>::from_data(
            TensorData::new(vec![-2.0f32, 0.0, 0.5, 200.0], [1, 4]),
            &dev,
        )
        .require_grad();
        let y = safe_elu(x.clone());
        let v = y.clone().into_data().try_to_vec::<f32>().unwrap();
        let want = [(-2.0f32).exp() - 1.0, 0.0, 0.5, 200.0];
        assert!(
            v.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6),
            "{v:?}"
        );
        let g = x
            .grad(&y.sum().backward())
            .unwrap()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        assert!(g.iter().all(|d| d.is_finite()), "gradient {g:?}");
        assert!((g[0] - (-2.0f32).exp()).abs() < 1e-6 && (g[3] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn shapes_and_seeded_init() {
        let dev = Device::flex();
        let cfg = PolicyConfig {
            actor_hidden_dims: vec![8, 4],
            critic_hidden_dims: vec![6],
            ..Default::default()
        };
        let make = || {
            ActorCritic::new(
                3,
                5,
                2,
                &cfg,
                &mut seeded_rng(7, SeedStream::Policy, 1),
                &dev,
            )
        };
        let (a, b) = (make(), make());
        let obs = Tensor::<2>::from_data(
            TensorData::new(vec![0.1f32, -0.2, 0.3, 1.0, 2.0, 3.0], [2, 3]),
            &dev,
        );
        let cobs = Tensor::<2>::zeros([2, 5], &dev);
        let ma = a
            .action_mean(obs.clone())
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let mb = b.action_mean(obs).into_data().try_to_vec::<f32>().unwrap();
        assert_eq!(ma.len(), 4);
        assert_eq!(ma, mb, "same seed, same network");
        assert_eq!(a.value(cobs).dims(), [2]);
        let ls = a.log_std().into_data().try_to_vec::<f32>().unwrap();
        assert_eq!(ls, vec![0.0, 0.0], "init_noise_std = 1 → log-std 0");
    }

    #[test]
    fn a_scaled_log_std_starts_at_the_initial_noise_and_survives_valid() {
        let dev = Device::flex();
        let cfg = PolicyConfig {
            actor_hidden_dims: vec![8],
            critic_hidden_dims: vec![8],
            init_noise_std: 0.5,
            log_std_scale: 20.0,
            ..Default::default()
        };
        let m = ActorCritic::new(
            3,
            3,
            2,
            &cfg,
            &mut seeded_rng(1, SeedStream::Policy, 0),
            &dev,
        );
        // The stored parameter is ln 0.5 / 20; the log-std it stands for is ln 0.5 = -0.693.
        let raw = m.log_std.val().into_data().try_to_vec::<f32>().unwrap();
        assert!((raw[0] - 0.5f32.ln() / 20.0).abs() < 1e-7, "{raw:?}");
        for model in [m.log_std(), m.valid().log_std()] {
            let ls = model.into_data().try_to_vec::<f32>().unwrap();
            assert!((ls[0] - 0.5f32.ln()).abs() < 1e-6, "{ls:?}");
        }
    }

    #[test]
    fn zero_init_actions_start_every_output_at_zero_and_keep_the_gradient_path() {
        let dev = Device::flex();
        let cfg = PolicyConfig {
            actor_hidden_dims: vec![8],
            critic_hidden_dims: vec![8],
            zero_init_actions: true,
            ..Default::default()
        };
        let m = ActorCritic::new(
            3,
            3,
            4,
            &cfg,
            &mut seeded_rng(2, SeedStream::Policy, 0),
            &dev,
        );
        let obs = Tensor::<2>::from_data(
            TensorData::new(vec![0.5f32, -1.0, 2.0, 3.0, 0.1, -0.7], [2, 3]),
            &dev,
        );
        let mean = m.action_mean(obs).into_data().try_to_vec::<f32>().unwrap();
        assert_eq!(mean, vec![0.0; 8], "the untrained policy corrects nothing");
        // Only the last layer is zeroed: the hidden layer keeps its random weights, so the
        // output layer's gradient (∝ the hidden activations) is not zero.
        let w0 = m.actor.layers[0]
            .weight
            .val()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        assert!(w0.iter().any(|&w| w != 0.0));
    }
}
