// SPDX-License-Identifier: GPL-3.0-or-later
// The parameter network on oneDNN: forward, backward-data and backward-weights convolution
// primitives, or our own kernels where they are faster (the data passes on
// blocked_convolution.hpp's, the weight gradient on weight_gradient.hpp's).
// Master weights live in plain OIHW (Glorot init and Adam work there); each primitive gets
// them reordered into whatever blocked layout it chose, our kernel packed for it.
#include "parameter_network.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <oneapi/dnnl/dnnl.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "adam.hpp"
#include "blocked_convolution.hpp"
#include "random.hpp"
#include "thread_count_scope.hpp"
#include "weight_gradient.hpp"

namespace sspc {

using dnnl::memory;
using tag = memory::format_tag;
using dt = memory::data_type;

namespace {

// The activation layouts oneDNN may pick for our shapes. All keep the batch outermost, so
// image n of a batch tensor starts at n * (size / batch) bytes.
tag layout_tag(const memory::desc& desc, const memory::dims& dims) {
    for (tag t : {tag::nchw, tag::nhwc, tag::nChw8c, tag::nChw16c, tag::nChw4c})
        if (memory::desc(dims, dt::f32, t) == desc) return t;
    throw std::runtime_error("parameter network: oneDNN chose an unsupported activation layout");
}

// Channels of one pixel that lie together in an activation layout, one such block's pixels
// after another (nhwc: all of them, one block; nchw: 1).
constexpr memory::dim kMaxChannelBlock = 64;
memory::dim channel_block(tag t, memory::dim channels) {
    memory::dim block = 0;
    if (t == tag::nChw16c)
        block = 16;
    else if (t == tag::nChw8c)
        block = 8;
    else if (t == tag::nChw4c)
        block = 4;
    else if (t == tag::nchw)
        block = 1;
    else if (t == tag::nhwc)
        block = channels;
    if (block < 1 || block > kMaxChannelBlock)
        throw std::runtime_error("parameter network: no bias pass for this activation layout");
    return block;
}

// Adds the bias to one channel block of `block` channels over `plane` pixels, `used` of them
// real, and for a hidden layer applies the ReLU. Inlined with a constant block where the
// layout has one, so that the pixel loop vectorises.
[[gnu::always_inline]] inline void add_bias_block(float* p, memory::dim plane, memory::dim block,
                                                  memory::dim used, const float* bias, bool relu) {
    if (used < block) {  // the last block, with padding channels that stay 0
        for (memory::dim i = 0; i < plane; ++i, p += block)
            for (memory::dim c = 0; c < used; ++c)
                p[c] = relu ? std::max(p[c] + bias[c], 0.0f) : p[c] + bias[c];
        return;
    }
    float b[kMaxChannelBlock];
    std::copy(bias, bias + block, b);
    if (relu)
        for (memory::dim i = 0; i < plane; ++i, p += block)
            for (memory::dim c = 0; c < block; ++c) p[c] = std::max(p[c] + b[c], 0.0f);
    else
        for (memory::dim i = 0; i < plane; ++i, p += block)
            for (memory::dim c = 0; c < block; ++c) p[c] += b[c];
}

// Adds the bias to an activation (tag t) and, for a hidden layer, applies the ReLU; padding
// channels of the last block stay as they are (0).
void add_bias(float* data, const memory::dims& dims, tag t, const float* bias, bool relu) {
    const memory::dim batch = dims[0], channels = dims[1], plane = dims[2] * dims[3];
    const memory::dim block = channel_block(t, channels);
    const memory::dim blocks = (channels + block - 1) / block;
#pragma omp parallel for collapse(2) schedule(static)
    for (memory::dim n = 0; n < batch; ++n)
        for (memory::dim b = 0; b < blocks; ++b) {
            float* p = data + (n * blocks + b) * plane * block;
            const memory::dim used = std::min(block, channels - b * block);
            const float* bb = bias + b * block;
            if (block == 16)
                add_bias_block(p, plane, 16, used, bb, relu);
            else if (block == 8)
                add_bias_block(p, plane, 8, used, bb, relu);
            else
                add_bias_block(p, plane, block, used, bb, relu);
        }
}

// One image's pass back through a layer's output (channel blocks of `block` over `plane`
// pixels): with `activation` (a hidden layer's, where no gated pass did it) through its
// ReLU, zero where the unit was off; then, with `bias_gradient` (where our weight gradient
// does not take it), each channel's sum over the pixels in a fixed order (four interleaved
// partial sums, so that the adds do not wait on each other). Inlined with a constant block
// where the layout has one, so that the pixel loop vectorises.
[[gnu::always_inline]] inline void relu_bias_backward(float* diff, const float* activation,
                                                      memory::dim channels, memory::dim plane,
                                                      memory::dim block, float* bias_gradient) {
    constexpr int kPartial = 4;
    for (memory::dim b = 0; b * block < channels; ++b) {
        float* p = diff + b * plane * block;
        if (activation) {
            const float* a = activation + b * plane * block;
            for (memory::dim i = 0; i < plane * block; ++i) p[i] = a[i] > 0.0f ? p[i] : 0.0f;
        }
        if (!bias_gradient) continue;
        float sums[kPartial][kMaxChannelBlock] = {};
        memory::dim i = 0;
        for (; i + kPartial <= plane; i += kPartial)
            for (int k = 0; k < kPartial; ++k)
                for (memory::dim c = 0; c < block; ++c) sums[k][c] += p[(i + k) * block + c];
        for (; i < plane; ++i)
            for (memory::dim c = 0; c < block; ++c) sums[0][c] += p[i * block + c];
        for (memory::dim c = 0; c < block && b * block + c < channels; ++c)
            bias_gradient[b * block + c] = (sums[0][c] + sums[1][c]) + (sums[2][c] + sums[3][c]);
    }
}

// Sums `count` pieces of `stride` floats into the first, in piece order (so the bits do
// not depend on which thread computed which piece), and returns it.
float* sum_pieces(std::vector<float>& pieces, int count, size_t stride) {
    float* total = pieces.data();
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < stride; ++i)
        for (int n = 1; n < count; ++n) total[i] += pieces[size_t(n) * stride + i];
    return total;
}

}  // namespace

// One conv layer's master parameters, their gradients and Adam state.
struct Layer {
    int in = 0, out = 0;
    std::vector<float> weights, bias, grad_weights, grad_bias;
    Adam adam_weights{0}, adam_bias{0};
    memory::dims weight_dims() const { return {out, in, 3, 3}; }
};

// One 3x3 convolution pass over a batch, out = conv(in, K) (stride 1, zero padding 1): a
// layer's forward, K = W, or its backward-data pass, K = T(W), W's transpose flipped,
// T(W)[i][o][8 - k] = W[o][i][k]. oneDNN computes conv(., K) with either of two kernels: its
// forward kernel with K, or its backward-data kernel with T(K) (the backward-data pass of
// conv(., T(K)) is conv(., K)). Which is faster depends on the ISA, so each pass is planned
// with either (benchmarks/RESULTS.md: "The network" for AVX2, "Fifth round" for AVX-512),
// or, where oneDNN's kernels are its AVX2 ones, with ours (`own`: blocked_convolution.hpp).
struct ConvPass {
    enum class Kernel { forward, backward_data, own };
    Kernel kernel = Kernel::forward;
    bool transposed = false;  // K = T(W)
    bool fused_bias = false;  // the primitive adds the bias (and applies the layer's ReLU)
    dnnl::primitive batch_wide, one_image;  // one_image: planned for one image, one thread
    memory weights;                         // K or T(K), as the primitive wants it
    memory::desc in_one, out_one;           // one image's input and output
    memory::desc scratchpad_one;
    // own: K packed (pack_convolution_kernel), the bias padded to whole channel blocks, the
    // channels of in and out, and whether the layer's ReLU follows. An own backward-data
    // pass also takes the ReLU of the layer it goes back into (run()'s gate).
    std::vector<float> own_kernel, own_bias;
    int inputs = 0, outputs = 0;
    bool relu = false;

    explicit operator bool() const { return kernel == Kernel::own || bool(batch_wide); }
    /// Whether the primitive's kernel is T(W) (else W).
    bool wants_transposed() const { return transposed != (kernel == Kernel::backward_data); }
    std::unordered_map<int, memory> args(const memory& in, const memory& out, const memory& bias,
                                         const memory& scratchpad) const {
        if (kernel == Kernel::backward_data)
            return {{DNNL_ARG_DIFF_DST, in},
                    {DNNL_ARG_WEIGHTS, weights},
                    {DNNL_ARG_DIFF_SRC, out},
                    {DNNL_ARG_SCRATCHPAD, scratchpad}};
        std::unordered_map<int, memory> a = {{DNNL_ARG_SRC, in},
                                             {DNNL_ARG_WEIGHTS, weights},
                                             {DNNL_ARG_DST, out},
                                             {DNNL_ARG_SCRATCHPAD, scratchpad}};
        if (fused_bias) a.emplace(DNNL_ARG_BIAS, bias);
        return a;
    }
};

// Primitives and buffers for one (batch, height, width, training) shape.
struct Plan {
    struct Step {
        // The layer's own forward primitive, planned with layouts left to oneDNN: it fixes
        // the activations' layouts and is the hint of the gradient primitives.
        dnnl::convolution_forward::primitive_desc fwd_pd;
        memory src, bias, dst;  // dst: this layer's activation (shared in inference)
        tag dst_tag = tag::undef;
        ConvPass forward;  // src -> dst
        // training only
        ConvPass backward_data;  // diff_dst -> diff_src (not for the first layer)
        memory diff_src;         // aliases the previous layer's diff_dst
        dnnl::convolution_backward_weights bwd_weights;
        memory bwd_src;  // the source in the weight gradient's layout (often = src)
        memory diff_dst, diff_weights;
        // Our weight gradient instead of oneDNN's (own_weight_gradient_fits()).
        bool own_weight_gradient = false;
        // the per-image path: one image at a time, single-threaded, fixed-order sum
        dnnl::convolution_backward_weights bwd_weights_one;
        memory::desc src_one, diff_dst_one;
        memory::desc diff_weights_one, scratchpad_one;
    };
    int batch = 0, height = 0, width = 0;
    bool training = false;
    memory user_input, user_output, user_grad_output;
    std::vector<Step> steps;
    int weights_version = -1;
    memory scratchpad;  // shared by every batch-wide primitive of the plan (one at a time)
    // The per-image primitives' scratchpads, one per thread, of the largest one's size.
    std::vector<memory> thread_scratchpads;
    size_t scratchpad_one_bytes = 0;
};

struct ParameterNetwork::Impl {
    dnnl::engine engine{dnnl::engine::kind::cpu, 0};
    dnnl::stream stream{engine};
    std::vector<Layer> layers;
    std::map<std::tuple<int, int, int, bool>, Plan> plans;
    Plan* last_training = nullptr;
    int version = 0;  // bumped by every Adam step: reorders of master weights are cached
    int adam_t = 0;
    std::vector<float> plain_gradient;  // one layer's gradient of one backward pass, OIHW
    // The weight gradient's pieces (an image's, or a band of its rows'), then their sum.
    std::vector<float> piece_gradients;
    std::vector<float> per_image_bias;  // each image's bias gradient, then summed
    int logical_inputs = 0;

    Plan& plan_for(int batch, int height, int width, bool training);
    bool plan_pass(ConvPass& pass, ConvPass::Kernel kernel, const memory::desc& in,
                   const memory::desc& out, bool transposed, bool bias, bool relu,
                   dnnl::prop_kind kind, bool jit_only, Plan& plan, size_t& scratchpad_bytes);
    void plan_either(ConvPass& pass, ConvPass::Kernel first, const memory::desc& in,
                     const memory::desc& out, bool transposed, bool bias, bool relu,
                     dnnl::prop_kind kind, Plan& plan, size_t& scratchpad_bytes);
    static void plan_own(ConvPass& pass, bool transposed, bool bias, bool relu, int inputs,
                         int outputs);
    void run(const ConvPass& pass, const memory& in, const memory& out, const memory& bias,
             Plan& plan, const memory* gate = nullptr);
    static void run_own(const ConvPass& pass, const memory& in, const memory& out, const Plan& plan,
                        const memory* gate);
    template <class Fn>
    void for_each_image(Plan& plan, const memory::desc& scratchpad, Fn&& fn);
    // Whether the plan's images share evenly among the threads: then each image runs on one
    // thread, single-threaded (faster than oneDNN's split of the batch, benchmarks/RESULTS.md).
    static bool images_share_evenly(const Plan& plan) {
        return plan.batch % omp_get_max_threads() == 0;
    }
    memory::desc first_layer_source(int batch, int height, int width);
    void own_weight_gradient(const Plan::Step& s, Layer& layer, int batch, size_t image_floats,
                             const float* diff_base);
    void upload_weights(Plan& plan);
    void reorder(memory from, memory to) { dnnl::reorder(from, to).execute(stream, from, to); }
};

ParameterNetwork::ParameterNetwork(int inputs, int outputs, int hidden_layers, int width,
                                   std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
    if (inputs < 1 || outputs < 1 || hidden_layers < 0 || width < 1)
        throw std::invalid_argument("parameter network: bad shape");
    SplitMix64 rng(seed);
    impl_->logical_inputs = inputs;
    for (int l = 0; l <= hidden_layers; ++l) {
        Layer layer;
        // oneDNN's fast weight-gradient kernels want the input channels in blocks of 16; the
        // padding channels are fed zeros, so their weights get zero gradients and stay 0.
        layer.in = l == 0 ? (inputs + 15) / 16 * 16 : width;
        const int real_in = l == 0 ? inputs : width;
        layer.out = l == hidden_layers ? outputs : width;
        const size_t n = size_t(layer.in) * layer.out * 9;
        // Glorot-uniform with Keras' fan sizes for a 3x3 kernel (OIHW order).
        const double limit = std::sqrt(6.0 / (9.0 * (real_in + layer.out)));
        layer.weights.assign(n, 0.0f);
        for (int o = 0; o < layer.out; ++o)
            for (int i = 0; i < real_in; ++i)
                for (int k = 0; k < 9; ++k)
                    layer.weights[(size_t(o) * layer.in + i) * 9 + k] =
                        float((2.0 * rng.uniform() - 1.0) * limit);
        layer.bias.assign(size_t(layer.out), 0.0f);
        layer.grad_weights.assign(n, 0.0f);
        layer.grad_bias.assign(size_t(layer.out), 0.0f);
        layer.adam_weights = Adam(n);
        layer.adam_bias = Adam(size_t(layer.out));
        impl_->layers.push_back(std::move(layer));
    }
}

ParameterNetwork::~ParameterNetwork() = default;

int ParameterNetwork::inputs() const { return impl_->logical_inputs; }
int ParameterNetwork::padded_inputs() const { return impl_->layers.front().in; }
int ParameterNetwork::outputs() const { return impl_->layers.back().out; }

long long ParameterNetwork::parameter_count() const {
    long long n = 0;
    for (const Layer& l : impl_->layers) n += (long long)(l.weights.size() + l.bias.size());
    const Layer& first = impl_->layers.front();
    return n - 9LL * first.out * (first.in - impl_->logical_inputs);
}

double ParameterNetwork::inference_bytes_per_pixel(int batch) const {
    const auto blocked = [](int channels) { return (channels + 15) / 16 * 16; };
    const Layer &first = impl_->layers.front(), &last = impl_->layers.back();
    int hidden = 0;
    for (size_t l = 0; l + 1 < impl_->layers.size(); ++l)
        hidden = std::max(hidden, blocked(impl_->layers[l].out));
    const int activations = impl_->layers.size() > 2 ? 2 : int(impl_->layers.size()) - 1;
    const double floats = 2.0 * first.in + activations * hidden + blocked(last.out) + last.out;
    return floats * sizeof(float) * batch;
}

int ParameterNetwork::receptive_radius() const { return int(impl_->layers.size()); }
int ParameterNetwork::bits_radius() const { return row_alignment() * receptive_radius(); }
int ParameterNetwork::row_alignment() const { return kImageTileRows; }

double ParameterNetwork::macs_per_pixel() const {
    double m = 0;
    for (const Layer& l : impl_->layers) m += 9.0 * l.in * l.out;
    const Layer& first = impl_->layers.front();
    return m - 9.0 * first.out * (first.in - impl_->logical_inputs);
}

std::vector<float> ParameterNetwork::parameters() const {
    std::vector<float> p;
    for (const Layer& l : impl_->layers) {
        p.insert(p.end(), l.weights.begin(), l.weights.end());
        p.insert(p.end(), l.bias.begin(), l.bias.end());
    }
    return p;
}

void ParameterNetwork::zero_gradients() {
    for (Layer& l : impl_->layers) {
        std::fill(l.grad_weights.begin(), l.grad_weights.end(), 0.0f);
        std::fill(l.grad_bias.begin(), l.grad_bias.end(), 0.0f);
    }
}

std::vector<float> ParameterNetwork::gradients() const {
    std::vector<float> g;
    for (const Layer& l : impl_->layers) {
        g.insert(g.end(), l.grad_weights.begin(), l.grad_weights.end());
        g.insert(g.end(), l.grad_bias.begin(), l.grad_bias.end());
    }
    return g;
}

void ParameterNetwork::set_parameters(const std::vector<float>& values) {
    size_t total = 0;
    for (const Layer& l : impl_->layers) total += l.weights.size() + l.bias.size();
    if (values.size() != total)
        throw std::invalid_argument("parameter network: set_parameters got " +
                                    std::to_string(values.size()) + " values, needs " +
                                    std::to_string(total));
    auto it = values.begin();
    for (Layer& l : impl_->layers) {
        std::copy(it, it + std::ptrdiff_t(l.weights.size()), l.weights.begin());
        it += std::ptrdiff_t(l.weights.size());
        std::copy(it, it + std::ptrdiff_t(l.bias.size()), l.bias.begin());
        it += std::ptrdiff_t(l.bias.size());
    }
    ++impl_->version;
}

ParameterNetwork::OptimiserState ParameterNetwork::optimiser_state() const {
    OptimiserState s;
    for (const Layer& l : impl_->layers)
        for (const Adam* a : {&l.adam_weights, &l.adam_bias}) {
            s.m.insert(s.m.end(), a->first_moment().begin(), a->first_moment().end());
            s.v.insert(s.v.end(), a->second_moment().begin(), a->second_moment().end());
        }
    s.steps = impl_->adam_t;
    return s;
}

void ParameterNetwork::set_optimiser_state(const OptimiserState& state) {
    size_t total = 0;
    for (const Layer& l : impl_->layers) total += l.weights.size() + l.bias.size();
    if (state.m.size() != total || state.v.size() != total || state.steps < 0 ||
        state.steps > std::numeric_limits<int>::max())
        throw std::invalid_argument("parameter network: set_optimiser_state got " +
                                    std::to_string(state.m.size()) + " values, needs " +
                                    std::to_string(total));
    size_t at = 0;
    for (Layer& l : impl_->layers)
        for (Adam* a : {&l.adam_weights, &l.adam_bias}) {
            a->set_moments(state.m.data() + at, state.v.data() + at);
            at += a->first_moment().size();
        }
    impl_->adam_t = int(state.steps);
}

// oneDNN has only a reference weight gradient for a plain NCHW input with few channels
// (our 13), hundreds of times slower than its JIT kernels; a blocked input layout gets the
// JIT kernels, and the following layers inherit its blocking. Returns the first layout
// whose forward and weight gradient both have JIT kernels.
memory::desc ParameterNetwork::Impl::first_layer_source(int batch, int height, int width) {
    using namespace dnnl;
    const Layer& layer = layers[0];
    const memory::dims dims = {batch, layer.in, height, width}, strides = {1, 1}, pad = {1, 1};
    const memory::desc weights_any(layer.weight_dims(), dt::f32, tag::any);
    const memory::desc bias_desc({layer.out}, dt::f32, tag::a);
    const memory::desc dst_any({batch, layer.out, height, width}, dt::f32, tag::any);
    // Widths that are not a multiple of 16 only get JIT kernels in 8-channel blocks.
    const bool wide = layer.out % 16 == 0;
    for (tag t : {wide ? tag::nChw16c : tag::nChw8c, wide ? tag::nChw8c : tag::nChw16c}) {
        const memory::desc src(dims, dt::f32, t);
        try {
            auto fwd = convolution_forward::primitive_desc(
                convolution_forward::desc(prop_kind::forward_training,
                                          algorithm::convolution_direct, src, weights_any,
                                          bias_desc, dst_any, strides, pad, pad),
                engine);
            auto bwd = convolution_backward_weights::primitive_desc(
                convolution_backward_weights::desc(algorithm::convolution_direct, src, weights_any,
                                                   bias_desc, fwd.dst_desc(), strides, pad, pad),
                engine, fwd);
            auto is_reference = [](const char* impl) {
                return std::string(impl).rfind("ref", 0) == 0;
            };
            if (!is_reference(fwd.impl_info_str()) && !is_reference(bwd.impl_info_str()) &&
                bwd.src_desc() == src)
                return src;
        } catch (const dnnl::error&) {
            // this layout is not available on this CPU; try the next
        }
    }
    return memory::desc(dims, dt::f32, tag::nchw);
}

// Whether a pass runs on our kernels (blocked_convolution.hpp, weight_gradient.hpp) rather
// than oneDNN's: where oneDNN's kernel for it (`onednn_impl`) is its AVX2 one, which ours
// beat (benchmarks/RESULTS.md, "The weight gradient" and "Winograd's convolution"; oneDNN's
// AVX-512 ones were not measured against them), and the activations are blocked by our
// vector width.
static bool ours_fit(const char* onednn_impl, std::initializer_list<memory::desc> activations) {
    const memory::dim block = image_block();
    return std::string(onednn_impl) == "jit:avx2" &&
           std::all_of(activations.begin(), activations.end(), [block](const memory::desc& desc) {
               const memory::dims dims = desc.dims();
               return channel_block(layout_tag(desc, dims), dims[1]) == block;
           });
}
static bool own_weight_gradient_fits(const dnnl::convolution_backward_weights::primitive_desc& pd) {
    return ours_fit(pd.impl_info_str(), {pd.src_desc(), pd.diff_dst_desc()});
}

// Which of oneDNN's two kernels runs our passes faster (see ConvPass): the forward one where
// oneDNN has an AVX-512 kernel, else (AVX2) the backward-data one.
static ConvPass::Kernel faster_kernel(const dnnl::convolution_forward::primitive_desc& natural) {
    return std::string(natural.impl_info_str()).find("avx512") != std::string::npos
               ? ConvPass::Kernel::forward
               : ConvPass::Kernel::backward_data;
}

// Plans `pass`, in -> out (these layouts) with `kernel`, batch-wide and for one image on one
// thread; with `bias` the layer's bias and, with `relu`, its ReLU, fused where the kernel can
// (the forward one). Returns false, and leaves `pass` empty, where oneDNN has no kernel of
// that kind for these layouts (with `jit_only`, no JIT one).
bool ParameterNetwork::Impl::plan_pass(ConvPass& pass, ConvPass::Kernel kernel,
                                       const memory::desc& in, const memory::desc& out,
                                       bool transposed, bool bias, bool relu, dnnl::prop_kind kind,
                                       bool jit_only, Plan& plan, size_t& scratchpad_bytes) {
    using namespace dnnl;
    const memory::dims one = {1, 1};
    const bool fuse = bias && kernel == ConvPass::Kernel::forward;
    primitive_attr attr;
    attr.set_scratchpad_mode(scratchpad_mode::user);  // ours: see plan_for
    if (fuse && relu) {
        post_ops ops;
        ops.append_eltwise(1.0f, algorithm::eltwise_relu, 0.0f, 0.0f);
        attr.set_post_ops(ops);
    }
    struct Planned {
        primitive prim;
        memory::desc weights, scratchpad;
    };
    // The primitive for i -> o, or an empty one where it would want other layouts (or, with
    // jit_only, is oneDNN's reference code).
    auto make = [&](const memory::desc& i, const memory::desc& o) -> Planned {
        const memory::dim ci = i.dims()[1], co = o.dims()[1];
        auto jit = [&](const auto& pd) {
            return !jit_only || std::string(pd.impl_info_str()).rfind("ref", 0) != 0;
        };
        if (kernel == ConvPass::Kernel::forward) {
            const memory::desc w({co, ci, 3, 3}, dt::f32, tag::any);
            const memory::desc b = fuse ? memory::desc({co}, dt::f32, tag::a) : memory::desc();
            const auto pd = convolution_forward::primitive_desc(
                convolution_forward::desc(kind, algorithm::convolution_direct, i, w, b, o, one, one,
                                          one),
                attr, engine);
            if (!jit(pd) || pd.src_desc() != i || pd.dst_desc() != o) return {};
            return {convolution_forward(pd), pd.weights_desc(), pd.scratchpad_desc()};
        }
        // The backward-data pass of the convolution o -> i.
        const memory::desc w({ci, co, 3, 3}, dt::f32, tag::any);
        const auto hint = convolution_forward::primitive_desc(
            convolution_forward::desc(prop_kind::forward_training, algorithm::convolution_direct, o,
                                      w, i, one, one, one),
            engine);
        const auto pd = convolution_backward_data::primitive_desc(
            convolution_backward_data::desc(algorithm::convolution_direct, o, w, i, one, one, one),
            attr, engine, hint);
        if (!jit(pd) || pd.diff_dst_desc() != i || pd.diff_src_desc() != o) return {};
        return {convolution_backward_data(pd), pd.weights_desc(), pd.scratchpad_desc()};
    };
    auto one_image = [](const memory::desc& batch) {
        memory::dims dims = batch.dims();
        const tag t = layout_tag(batch, dims);
        dims[0] = 1;
        return memory::desc(dims, dt::f32, t);
    };
    try {
        const Planned wide = make(in, out);
        if (!wide.prim) return false;
        // oneDNN fixes its work split when a primitive is created: one thread's.
        const memory::desc in_one = one_image(in), out_one = one_image(out);
        const ThreadCountScope one_thread(1);
        const Planned single = make(in_one, out_one);
        if (!single.prim) return false;
        pass.kernel = kernel, pass.transposed = transposed, pass.fused_bias = fuse;
        pass.batch_wide = wide.prim, pass.one_image = single.prim;
        pass.weights = memory(wide.weights, engine);
        pass.in_one = in_one, pass.out_one = out_one;
        pass.scratchpad_one = single.scratchpad;
        scratchpad_bytes = std::max(scratchpad_bytes, wide.scratchpad.get_size());
        plan.scratchpad_one_bytes =
            std::max(plan.scratchpad_one_bytes, single.scratchpad.get_size());
        return true;
    } catch (const dnnl::error&) {
        return false;  // no such primitive for this shape
    }
}

// Plans `pass` with kernel `first`, or the other one where oneDNN has no JIT kernel of that,
// or else (narrow layers) with whatever code oneDNN has for the pass's own kind.
void ParameterNetwork::Impl::plan_either(ConvPass& pass, ConvPass::Kernel first,
                                         const memory::desc& in, const memory::desc& out,
                                         bool transposed, bool bias, bool relu,
                                         dnnl::prop_kind kind, Plan& plan,
                                         size_t& scratchpad_bytes) {
    const ConvPass::Kernel second = first == ConvPass::Kernel::forward
                                        ? ConvPass::Kernel::backward_data
                                        : ConvPass::Kernel::forward;
    for (ConvPass::Kernel k : {first, second})
        if (plan_pass(pass, k, in, out, transposed, bias, relu, kind, true, plan, scratchpad_bytes))
            return;
    const ConvPass::Kernel own =
        transposed ? ConvPass::Kernel::backward_data : ConvPass::Kernel::forward;
    if (!plan_pass(pass, own, in, out, transposed, bias, relu, kind, false, plan, scratchpad_bytes))
        throw std::runtime_error("parameter network: oneDNN has no convolution for a " +
                                 std::to_string(in.dims()[1]) + " -> " +
                                 std::to_string(out.dims()[1]) + " channel layer");
}

// Plans `pass` on our kernel (ours_fit()): `inputs` -> `outputs` channels, with `bias` the
// layer's bias and, with `relu`, its ReLU fused.
void ParameterNetwork::Impl::plan_own(ConvPass& pass, bool transposed, bool bias, bool relu,
                                      int inputs, int outputs) {
    pass.kernel = ConvPass::Kernel::own, pass.transposed = transposed, pass.fused_bias = bias;
    pass.relu = relu, pass.inputs = inputs, pass.outputs = outputs;
    pass.own_kernel.resize(convolution_kernel_floats(inputs, outputs));
    const size_t block = size_t(image_block());
    if (bias) pass.own_bias.assign((size_t(outputs) + block - 1) / block * block, 0.0f);
}

// Calls fn(n, stream, scratchpad) for every image n of the plan's batch, the images shared
// among the OpenMP threads and each run single-threaded, with the thread's own stream and
// scratchpad (`scratchpad`: the descriptor of the primitive that fn runs).
template <class Fn>
void ParameterNetwork::Impl::for_each_image(Plan& plan, const memory::desc& scratchpad, Fn&& fn) {
    while (plan.thread_scratchpads.size() < size_t(omp_get_max_threads()))
        plan.thread_scratchpads.emplace_back(
            memory::desc({memory::dim(std::max<size_t>(plan.scratchpad_one_bytes, 1))}, dt::u8,
                         tag::x),
            engine);
#pragma omp parallel
    {
        dnnl::stream own(engine);
        const memory thread_scratchpad(
            scratchpad, engine,
            plan.thread_scratchpads[size_t(omp_get_thread_num())].get_data_handle());
#pragma omp for schedule(static)
        for (int n = 0; n < plan.batch; ++n) {
            fn(n, own, thread_scratchpad);
            own.wait();
        }
    }
}

// Runs `pass` over a batch: one image per thread where the images share evenly among the
// threads (the same bits as batch-wide: no convolution pass splits a sum between threads);
// else batch-wide. `gate` (out's shape and layout) is applied by our kernel only
// (convolve()); oneDNN's passes leave it to the caller.
void ParameterNetwork::Impl::run(const ConvPass& pass, const memory& in, const memory& out,
                                 const memory& bias, Plan& plan, const memory* gate) {
    const int batch = plan.batch;
    if (pass.kernel == ConvPass::Kernel::own) {
        run_own(pass, in, out, plan, gate);
        return;
    }
    if (!images_share_evenly(plan)) {
        pass.batch_wide.execute(stream, pass.args(in, out, bias, plan.scratchpad));
        stream.wait();
        return;
    }
    const size_t in_bytes = in.get_desc().get_size() / size_t(batch);
    const size_t out_bytes = out.get_desc().get_size() / size_t(batch);
    char* const in_base = static_cast<char*>(in.get_data_handle());
    char* const out_base = static_cast<char*>(out.get_data_handle());
    for_each_image(plan, pass.scratchpad_one, [&](int n, dnnl::stream& own, const memory& pad) {
        pass.one_image.execute(
            own,
            pass.args(memory(pass.in_one, engine, in_base + size_t(n) * in_bytes),
                      memory(pass.out_one, engine, out_base + size_t(n) * out_bytes), bias, pad));
    });
}

// Pieces of each image's rows that our kernels compute apart (run_own(), own_weight_gradient()):
// a fixed number, so that the sums are the same for any thread count, and enough that a batch
// not divisible by the thread count still shares evenly.
constexpr int kRowPieces = 4;

// Runs `pass` on our kernel over a batch, each piece of each image's rows (whole tile rows
// of the kernel) by one thread. Each output is computed once, the same way whichever thread
// computes it.
void ParameterNetwork::Impl::run_own(const ConvPass& pass, const memory& in, const memory& out,
                                     const Plan& plan, const memory* gate) {
    const int batch = plan.batch, height = plan.height, width = plan.width;
    const size_t in_floats = in.get_desc().get_size() / sizeof(float) / size_t(batch);
    const size_t out_floats = out.get_desc().get_size() / sizeof(float) / size_t(batch);
    const float* in_base = static_cast<const float*>(in.get_data_handle());
    float* out_base = static_cast<float*>(out.get_data_handle());
    const float* gate_base = gate ? static_cast<const float*>(gate->get_data_handle()) : nullptr;
    const int pieces = batch * kRowPieces;
    const float* bias = pass.own_bias.empty() ? nullptr : pass.own_bias.data();
#pragma omp parallel for schedule(static)
    for (int piece = 0; piece < pieces; ++piece) {
        const int n = piece / kRowPieces, k = piece % kRowPieces;
        const BlockedImage x{in_base + size_t(n) * in_floats, pass.inputs, height, width};
        convolve(out_base + size_t(n) * out_floats, x, pass.own_kernel.data(), pass.outputs, bias,
                 pass.relu, gate_base ? gate_base + size_t(n) * out_floats : nullptr,
                 band_first_row(k, kRowPieces, height), band_first_row(k + 1, kRowPieces, height));
    }
}

Plan& ParameterNetwork::Impl::plan_for(int batch, int height, int width, bool training) {
    const auto key = std::make_tuple(batch, height, width, training);
    auto found = plans.find(key);
    if (found != plans.end()) return found->second;
    // Inference plans hold a whole pass's activations: keep only the newest (slabs of a
    // large frame come in up to three heights, and each frame is inferred once or per epoch).
    if (!training)
        for (auto it = plans.begin(); it != plans.end();)
            it = std::get<3>(it->first) ? std::next(it) : plans.erase(it);

    using namespace dnnl;
    Plan plan;
    plan.batch = batch, plan.height = height, plan.width = width, plan.training = training;
    const memory::dims strides = {1, 1}, padding = {1, 1};
    const prop_kind kind = training ? prop_kind::forward_training : prop_kind::forward_inference;
    const memory::desc user_desc({batch, layers[0].in, height, width}, dt::f32, tag::nchw);
    plan.user_input = memory(user_desc, engine, DNNL_MEMORY_NONE);
    // The blocked layout also keeps oneDNN off its GEMM convolution, whose reduction order
    // depends on the thread count.
    memory::desc src_desc = first_layer_source(batch, height, width);

    size_t scratchpad_bytes = 0;
    for (size_t l = 0; l < layers.size(); ++l) {
        const Layer& layer = layers[l];
        const bool hidden = l + 1 < layers.size();
        const memory::dims dst_dims = {batch, layer.out, height, width};
        memory::desc weights_any(layer.weight_dims(), dt::f32, tag::any);
        memory::desc bias_desc({layer.out}, dt::f32, tag::a);
        memory::desc dst_any(dst_dims, dt::f32, tag::any);
        primitive_attr attr;
        if (hidden) {
            post_ops ops;
            ops.append_eltwise(1.0f, algorithm::eltwise_relu, 0.0f, 0.0f);
            attr.set_post_ops(ops);
        }
        // One scratchpad per plan, owned by us: the library-managed one is released and
        // re-allocated (page faults, zeroing) around executions.
        primitive_attr own_scratchpad;
        own_scratchpad.set_scratchpad_mode(scratchpad_mode::user);
        attr.set_scratchpad_mode(scratchpad_mode::user);
        Plan::Step s;
        s.fwd_pd = convolution_forward::primitive_desc(
            convolution_forward::desc(kind, algorithm::convolution_direct, src_desc, weights_any,
                                      bias_desc, dst_any, strides, padding, padding),
            attr, engine);
        s.src = l == 0 ? (s.fwd_pd.src_desc() == user_desc ? plan.user_input
                                                           : memory(s.fwd_pd.src_desc(), engine))
                       : plan.steps[l - 1].dst;
        s.bias = memory(bias_desc, engine);
        // Inference keeps no activations for a backward pass: layer l writes over layer
        // l - 2's output (same shape and layout), so a frame needs two activation buffers
        // instead of one per layer.
        const memory::desc dst_desc = s.fwd_pd.dst_desc();
        const bool reuse = !training && l >= 2 && plan.steps[l - 2].dst.get_desc() == dst_desc;
        s.dst = reuse ? plan.steps[l - 2].dst : memory(dst_desc, engine);
        s.dst_tag = layout_tag(dst_desc, dst_dims);
        const ConvPass::Kernel kernel = faster_kernel(s.fwd_pd);
        const bool own = ours_fit(s.fwd_pd.impl_info_str(), {s.src.get_desc(), dst_desc});
        if (own)
            plan_own(s.forward, false, true, hidden, layer.in, layer.out);
        else
            plan_either(s.forward, kernel, s.src.get_desc(), dst_desc, false, true, hidden, kind,
                        plan, scratchpad_bytes);

        if (training) {
            s.diff_dst = memory(dst_desc, engine);
            if (l > 0) {
                s.diff_src = plan.steps[l - 1].diff_dst;
                if (own)
                    plan_own(s.backward_data, true, false, false, layer.out, layer.in);
                else
                    plan_either(s.backward_data, kernel, dst_desc, s.diff_src.get_desc(), true,
                                false, false, prop_kind::forward_training, plan, scratchpad_bytes);
            }
            // The weight gradient may want its source in another layout than the forward
            // (the first layer's plain NCHW input has only a reference implementation). Its
            // bias gradient is ours (backward()), in the ReLU's pass over the same data.
            const memory::dims src_dims = {batch, layer.in, height, width};
            const auto bwd_weights_pd = convolution_backward_weights::primitive_desc(
                convolution_backward_weights::desc(
                    algorithm::convolution_direct, memory::desc(src_dims, dt::f32, tag::any),
                    weights_any, dst_desc, strides, padding, padding),
                own_scratchpad, engine, s.fwd_pd);
            const memory::desc src_used = bwd_weights_pd.src_desc();
            s.bwd_src = src_used == s.src.get_desc() ? s.src : memory(src_used, engine);
            s.own_weight_gradient = own_weight_gradient_fits(bwd_weights_pd);
            if (!s.own_weight_gradient) {
                s.bwd_weights = convolution_backward_weights(bwd_weights_pd);
                scratchpad_bytes =
                    std::max(scratchpad_bytes, bwd_weights_pd.scratchpad_desc().get_size());
                s.diff_weights = memory(bwd_weights_pd.diff_weights_desc(), engine);
                // Deterministic variant: planned for one thread (oneDNN fixes its work split, and
                // its barriers, when the primitive is created), run one image per OpenMP thread,
                // so each image's gradient is computed the same way on any machine.
                const memory::dims one_src = {1, layer.in, height, width};
                const memory::dims one_dst = {1, layer.out, height, width};
                s.src_one = memory::desc(one_src, dt::f32, layout_tag(src_used, src_dims));
                s.diff_dst_one = memory::desc(one_dst, dt::f32, layout_tag(dst_desc, dst_dims));
                const ThreadCountScope one_thread(1);
                auto one_fwd = convolution_forward::primitive_desc(
                    convolution_forward::desc(prop_kind::forward_training,
                                              algorithm::convolution_direct, s.src_one, weights_any,
                                              bias_desc, s.diff_dst_one, strides, padding, padding),
                    attr, engine);
                // Concurrent executions: each thread brings its own scratchpad.
                auto one_pd = convolution_backward_weights::primitive_desc(
                    convolution_backward_weights::desc(algorithm::convolution_direct, s.src_one,
                                                       weights_any, s.diff_dst_one, strides,
                                                       padding, padding),
                    own_scratchpad, engine, one_fwd);
                s.bwd_weights_one = convolution_backward_weights(one_pd);
                s.diff_weights_one = one_pd.diff_weights_desc();
                s.scratchpad_one = one_pd.scratchpad_desc();
                plan.scratchpad_one_bytes =
                    std::max(plan.scratchpad_one_bytes, s.scratchpad_one.get_size());
            }
        }
        src_desc = s.fwd_pd.dst_desc();
        plan.steps.push_back(std::move(s));
    }
    plan.scratchpad =
        memory({{memory::dim(std::max<size_t>(scratchpad_bytes, 1))}, dt::u8, tag::x}, engine);
    const memory::desc out_desc({batch, layers.back().out, height, width}, dt::f32, tag::nchw);
    plan.user_output = memory(out_desc, engine);
    if (training) plan.user_grad_output = memory(out_desc, engine, DNNL_MEMORY_NONE);
    return plans.emplace(key, std::move(plan)).first->second;
}

// T(W)[i][o][8 - k] = W[o][i][k] of a layer's weights, OIHW.
static std::vector<float> transpose(const Layer& layer) {
    std::vector<float> t(layer.weights.size());
    for (int o = 0; o < layer.out; ++o)
        for (int i = 0; i < layer.in; ++i)
            for (int k = 0; k < 9; ++k)
                t[(size_t(i) * layer.out + o) * 9 + size_t(8 - k)] =
                    layer.weights[(size_t(o) * layer.in + i) * 9 + size_t(k)];
    return t;
}

void ParameterNetwork::Impl::upload_weights(Plan& plan) {
    if (plan.weights_version == version) return;
    for (size_t l = 0; l < layers.size(); ++l) {
        Layer& layer = layers[l];
        Plan::Step& s = plan.steps[l];
        memory master({layer.weight_dims(), dt::f32, tag::oihw}, engine, layer.weights.data());
        std::vector<float> t;  // T(W)[i][o][8 - k] = W[o][i][k], made where a pass wants it
        memory transposed;
        for (ConvPass* pass : {&s.forward, &s.backward_data}) {
            if (!*pass) continue;
            if (pass->kernel == ConvPass::Kernel::own) {
                if (pass->transposed && t.empty()) t = transpose(layer);
                pack_convolution_kernel(pass->own_kernel.data(),
                                        pass->transposed ? t.data() : layer.weights.data(),
                                        pass->inputs, pass->outputs);
                if (!pass->own_bias.empty())
                    std::copy(layer.bias.begin(), layer.bias.end(), pass->own_bias.begin());
                continue;
            }
            if (pass->wants_transposed() && !transposed) {
                if (t.empty()) t = transpose(layer);
                transposed =
                    memory({{layer.in, layer.out, 3, 3}, dt::f32, tag::oihw}, engine, t.data());
            }
            reorder(pass->wants_transposed() ? transposed : master, pass->weights);
        }
        stream.wait();  // `t` dies here
        std::copy(layer.bias.begin(), layer.bias.end(),
                  static_cast<float*>(s.bias.get_data_handle()));
    }
    plan.weights_version = version;
}

const float* ParameterNetwork::forward(const float* input, int batch, int height, int width,
                                       bool for_training,
                                       const std::function<bool()>& between_layers) {
    Impl& m = *impl_;
    Plan& plan = m.plan_for(batch, height, width, for_training);
    m.upload_weights(plan);
    plan.user_input.set_data_handle(const_cast<float*>(input));
    if (plan.steps[0].src != plan.user_input) m.reorder(plan.user_input, plan.steps[0].src);
    if (between_layers && !between_layers()) return nullptr;  // the input's reorder and plan
    for (size_t l = 0; l < plan.steps.size(); ++l) {
        Plan::Step& s = plan.steps[l];
        m.run(s.forward, s.src, s.dst, s.bias, plan);
        if (!s.forward.fused_bias)
            add_bias(static_cast<float*>(s.dst.get_data_handle()), s.dst.get_desc().dims(),
                     s.dst_tag, static_cast<const float*>(s.bias.get_data_handle()),
                     l + 1 < plan.steps.size());
        if (between_layers) {
            m.stream.wait();
            if (!between_layers()) return nullptr;
        }
    }
    m.reorder(plan.steps.back().dst, plan.user_output);
    m.stream.wait();
    if (for_training) m.last_training = &plan;
    return static_cast<const float*>(plan.user_output.get_data_handle());
}

// Layer `s`'s weight gradient of this pass into plain_gradient (OIHW), its bias gradient
// added to the layer's: each piece of each image's rows by one thread, then the pieces summed
// in order.
void ParameterNetwork::Impl::own_weight_gradient(const Plan::Step& s, Layer& layer, int batch,
                                                 size_t image_floats, const float* diff_base) {
    const memory::dims dims = s.diff_dst.get_desc().dims();
    const int height = int(dims[2]), width = int(dims[3]);
    const size_t floats = weight_gradient_floats(layer.in, layer.out);
    const int pieces = batch * kRowPieces;
    piece_gradients.resize(size_t(pieces) * floats);
    const size_t src_floats = s.bwd_src.get_desc().get_size() / sizeof(float) / size_t(batch);
    const float* src_base = static_cast<const float*>(s.bwd_src.get_data_handle());
#pragma omp parallel for schedule(static)
    for (int piece = 0; piece < pieces; ++piece) {
        const int n = piece / kRowPieces, k = piece % kRowPieces;
        const BlockedImage x{src_base + size_t(n) * src_floats, layer.in, height, width};
        const BlockedImage g{diff_base + size_t(n) * image_floats, layer.out, height, width};
        weight_gradient(piece_gradients.data() + size_t(piece) * floats, x, g,
                        band_first_row(k, kRowPieces, height),
                        band_first_row(k + 1, kRowPieces, height));
    }
    const float* total = sum_pieces(piece_gradients, pieces, floats);
    std::fill(plain_gradient.begin(), plain_gradient.end(), 0.0f);
    add_to_oihw(plain_gradient.data(), total, layer.in, layer.out);
    add_to_bias(layer.grad_bias.data(), total, layer.in, layer.out);
}

void ParameterNetwork::backward(const float* grad_output, bool deterministic) {
    Impl& m = *impl_;
    if (!m.last_training) throw std::logic_error("parameter network: backward before forward");
    Plan& plan = *m.last_training;
    plan.user_grad_output.set_data_handle(const_cast<float*>(grad_output));
    m.reorder(plan.user_grad_output, plan.steps.back().diff_dst);
    // Weight gradients image by image, each single-threaded, where the images share evenly
    // among the threads or when asked for bits that do not depend on the thread count.
    const bool per_image = deterministic || Impl::images_share_evenly(plan);

    for (size_t l = m.layers.size(); l-- > 0;) {
        Plan::Step& s = plan.steps[l];
        Layer& layer = m.layers[l];
        // Through this layer's ReLU and its bias, image by image, except what our kernels
        // do: an own backward-data pass of the layer above applied the ReLU (its gate), and
        // our weight gradient sums the bias gradient.
        const bool hidden = l + 1 < m.layers.size();
        const bool gated =
            hidden && plan.steps[l + 1].backward_data.kernel == ConvPass::Kernel::own;
        const bool own_bias = s.own_weight_gradient;
        const int batch = plan.batch;
        const memory::dims dims = s.diff_dst.get_desc().dims();
        const memory::dim block = channel_block(layout_tag(s.diff_dst.get_desc(), dims), layer.out);
        const memory::dim plane = dims[2] * dims[3];
        const size_t image_floats = s.diff_dst.get_desc().get_size() / sizeof(float) / batch;
        float* diff_base = static_cast<float*>(s.diff_dst.get_data_handle());
        const float* dst_base =
            hidden && !gated ? static_cast<const float*>(s.dst.get_data_handle()) : nullptr;
        std::vector<float>& bias_sums = m.per_image_bias;
        bias_sums.resize(size_t(batch) * size_t(layer.out));
        if (dst_base || !own_bias) {
#pragma omp parallel for schedule(static)
            for (int n = 0; n < batch; ++n) {
                float* diff = diff_base + size_t(n) * image_floats;
                const float* act = dst_base ? dst_base + size_t(n) * image_floats : nullptr;
                float* sums = own_bias ? nullptr : bias_sums.data() + size_t(n) * size_t(layer.out);
                if (block == 16)
                    relu_bias_backward(diff, act, layer.out, plane, 16, sums);
                else if (block == 8)
                    relu_bias_backward(diff, act, layer.out, plane, 8, sums);
                else
                    relu_bias_backward(diff, act, layer.out, plane, block, sums);
            }
        }
        // This pass's bias gradient, summed in image order (or taken from our weight
        // gradient's pieces, below), then added (as the weights' are).
        if (!own_bias)
            for (int i = 0; i < layer.out; ++i) {
                float pass_sum = 0.0f;
                for (int n = 0; n < batch; ++n)
                    pass_sum += bias_sums[size_t(n) * size_t(layer.out) + size_t(i)];
                layer.grad_bias[size_t(i)] += pass_sum;
            }
        // This pass's weight gradient in OIHW, added to the accumulated one below.
        std::vector<float>& plain = m.plain_gradient;
        plain.resize(layer.grad_weights.size());
        memory plain_memory({layer.weight_dims(), dt::f32, tag::oihw}, m.engine, plain.data());
        if (s.bwd_src != s.src) m.reorder(s.src, s.bwd_src);
        if (s.own_weight_gradient) {
            m.own_weight_gradient(s, layer, batch, image_floats, diff_base);
        } else if (!per_image) {
            s.bwd_weights.execute(m.stream, {{DNNL_ARG_SRC, s.bwd_src},
                                             {DNNL_ARG_DIFF_DST, s.diff_dst},
                                             {DNNL_ARG_DIFF_WEIGHTS, s.diff_weights},
                                             {DNNL_ARG_SCRATCHPAD, plan.scratchpad}});
            m.reorder(s.diff_weights, plain_memory);
        } else {
            // Each image's gradient by one thread, then their sum in image order (in the
            // primitive's blocked layout: one reorder per layer, not one per image).
            const size_t stride = s.diff_weights_one.get_size() / sizeof(float);
            std::vector<float>& per_image_sums = m.piece_gradients;
            per_image_sums.resize(size_t(batch) * stride);
            const size_t src_bytes = s.bwd_src.get_desc().get_size() / size_t(batch);
            const size_t dst_bytes = s.diff_dst.get_desc().get_size() / size_t(batch);
            char* src_base = static_cast<char*>(s.bwd_src.get_data_handle());
            char* dst_base = static_cast<char*>(s.diff_dst.get_data_handle());
            m.for_each_image(
                plan, s.scratchpad_one, [&](int n, dnnl::stream& stream, const memory& scratchpad) {
                    float* out = per_image_sums.data() + size_t(n) * stride;
                    s.bwd_weights_one.execute(
                        stream,
                        {{DNNL_ARG_SRC, memory(s.src_one, m.engine, src_base + n * src_bytes)},
                         {DNNL_ARG_DIFF_DST,
                          memory(s.diff_dst_one, m.engine, dst_base + n * dst_bytes)},
                         {DNNL_ARG_DIFF_WEIGHTS, memory(s.diff_weights_one, m.engine, out)},
                         {DNNL_ARG_SCRATCHPAD, scratchpad}});
                });
            float* total = sum_pieces(per_image_sums, batch, stride);
            m.reorder(memory(s.diff_weights_one, m.engine, total), plain_memory);
        }
        m.stream.wait();
        for (size_t i = 0; i < plain.size(); ++i) layer.grad_weights[i] += plain[i];
        // Into layer l - 1's outputs, through its ReLU where our kernel runs the pass: the
        // units that were on are where layer l's input (their output) is > 0.
        if (l > 0) m.run(s.backward_data, s.diff_dst, s.diff_src, {}, plan, &s.src);
    }
    m.stream.wait();
}

void ParameterNetwork::adam_step(float learning_rate) {
    Impl& m = *impl_;
    ++m.adam_t;
    for (Layer& l : m.layers) {
        l.adam_weights.step(l.weights.data(), l.grad_weights.data(), learning_rate, m.adam_t);
        l.adam_bias.step(l.bias.data(), l.grad_bias.data(), learning_rate, m.adam_t);
    }
    zero_gradients();
    ++m.version;
}

}  // namespace sspc
