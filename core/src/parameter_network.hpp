// SPDX-License-Identifier: GPL-3.0-or-later
// The small CNN that predicts the combination's per-pixel parameters, on oneDNN.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace sspc {

/// hidden_layers × (3×3 conv, `width` filters, ReLU), then a 3×3 conv to `outputs` channels;
/// zero "same" padding, Glorot-uniform kernels, zero biases, Adam (Keras form). Tensors
/// exchanged with the caller are planar NCHW float32.
class ParameterNetwork {
  public:
    ParameterNetwork(int inputs, int outputs, int hidden_layers, int width, std::uint64_t seed);
    ~ParameterNetwork();
    ParameterNetwork(const ParameterNetwork&) = delete;
    ParameterNetwork& operator=(const ParameterNetwork&) = delete;

    /// Runs the network on `batch` images of height×width (input: NCHW with padded_inputs()
    /// channels per image, those past inputs() zero)
    /// and returns the raw outputs (NCHW, `outputs` channels), valid until the next call.
    /// With `for_training`, keeps the activations that backward() needs. `between_layers`
    /// (optional) is called before the first layer and after each; when it returns false the
    /// pass stops there and forward() returns nullptr (a cancelled run: on a 1080p frame the
    /// whole pass takes seconds).
    const float* forward(const float* input, int batch, int height, int width, bool for_training,
                         const std::function<bool()>& between_layers = {});

    /// Back-propagates d(loss)/d(outputs) (NCHW, the shape of the last training forward())
    /// and adds the weight gradients to the accumulated ones, so that a batch can be passed
    /// through the network in several smaller pieces. `deterministic`: fixed-order
    /// reduction over the images, so the gradients do not depend on the thread count (chosen
    /// without it too where the batch divides evenly among the threads: it is faster there;
    /// the weight gradient of weight_gradient.hpp, where it runs, always sums in one order).
    void backward(const float* grad_output, bool deterministic);

    /// One Adam step (beta1 0.9, beta2 0.999, eps 1e-7, Keras' bias correction) with the
    /// gradients accumulated since the last step; then zeroes them.
    void adam_step(float learning_rate);

    /// Discards the accumulated gradients.
    void zero_gradients();

    long long parameter_count() const;
    int inputs() const;
    /// Channels per image that forward() reads: inputs() rounded up to 16 (zeros after).
    int padded_inputs() const;
    int outputs() const;
    /// Bytes per pixel that an inference forward() of `batch` images allocates (the input,
    /// its blocked copy, the activations it alternates between, the outputs).
    double inference_bytes_per_pixel(int batch) const;
    /// How far an output pixel sees: one pixel per 3×3 layer. An output at least this far
    /// inside an image depends on no zero padding.
    int receptive_radius() const;
    /// How far the bits of an output pixel reach: row_alignment() pixels per layer, as our
    /// convolution (blocked_convolution.hpp) computes each tile of that many rows and columns
    /// of outputs from the inputs around it, whose roundings mix them all. A pass over a band
    /// of an image's rows that starts on a multiple of row_alignment() gives the rows at least
    /// this far inside the band (or at the image's top and bottom) the bits of the whole
    /// image's pass.
    int bits_radius() const;
    /// The rows of the tiles of bits_radius() (kImageTileRows).
    int row_alignment() const;
    /// Multiply-adds per pixel of one forward pass, padding excluded (for FLOP counts).
    double macs_per_pixel() const;

    /// Flattened weights and biases, layer by layer (OIHW over padded_inputs() for the first
    /// layer, then bias), and the gradients of the last backward() in the same order: for
    /// tests and finite-difference checks. gradients() is the accumulated sum.
    std::vector<float> parameters() const;
    std::vector<float> gradients() const;
    /// Replaces every parameter (the layout of parameters()); throws on a size mismatch.
    void set_parameters(const std::vector<float>& values);

    /// Adam's state: both moments in the layout of parameters() and the step count.
    struct OptimiserState {
        std::vector<float> m, v;
        long long steps = 0;
    };
    OptimiserState optimiser_state() const;
    /// Replaces Adam's state (the layout of optimiser_state()); throws on a size mismatch.
    void set_optimiser_state(const OptimiserState& state);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace sspc
