//! A ReLU MLP and the seeded `nn.Linear`-style initialisation shared by the CVAE's networks.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// `nn.Linear`-style layer: weight [input, output] and bias [output] ~ U(±1/√input), drawn from
/// `rng` so a seed fixes the network bit for bit.
pub fn linear(input: usize, output: usize, rng: &mut ChaCha8Rng, device: &Device) -> Linear {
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

/// `Linear → ReLU → … → Linear`; with `relu_last` a ReLU also follows the last layer.
#[derive(Module, Debug)]
pub struct Mlp {
    pub layers: Vec<Linear>,
    #[module(skip)]
    pub relu_last: bool,
}

impl Mlp {
    /// Sizes `input → hidden… → output`.
    pub fn new(
        input: usize,
        hidden: &[usize],
        output: usize,
        relu_last: bool,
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
        Mlp { layers, relu_last }
    }

    /// # Shapes: `x` [..., input] → [..., output] (any rank; the last axis is the feature).
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        let last = self.layers.len() - 1;
        let mut x = x;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last || self.relu_last {
                x = relu(x);
            }
        }
        x
    }
}
