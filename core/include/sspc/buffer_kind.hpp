// SPDX-License-Identifier: GPL-3.0-or-later
// The kinds of buffer one half of a frame gives, and the two halves: how every surface
// (the engine, the OpenImageIO operator, the command, Python) names an input buffer.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace sspc {

/// The buffers of one half (one seed) of a frame, in a fixed order.
enum class BufferKind : int { Noisy, Denoised, Albedo, Normal, Visibility, Depth };
inline constexpr int kBufferKinds = 6;
inline constexpr std::array<BufferKind, kBufferKinds> kAllBufferKinds = {
    BufferKind::Noisy,  BufferKind::Denoised,   BufferKind::Albedo,
    BufferKind::Normal, BufferKind::Visibility, BufferKind::Depth};

/// The two independent halves of a frame (two seeds, half the samples each).
enum class Half : int { A, B };
inline constexpr std::array<Half, 2> kBothHalves = {Half::A, Half::B};

/// "noisy", "denoised", "albedo", "normal", "visibility", "depth".
std::string_view buffer_kind_name(BufferKind kind);

/// Channels the engine reads: 3 for the colours, albedo and normal (XYZ); 1 for visibility
/// (e.g. AO) and depth.
int buffer_kind_channels(BufferKind kind);

/// Whether a correction needs the buffer (noisy and denoised); the others are features a
/// frame may give or not.
bool buffer_kind_required(BufferKind kind);

/// "noisy_a", "depth_b": the name of one buffer in errors, reports and Python keywords (and,
/// with dashes, in the command's options).
std::string buffer_name(Half half, BufferKind kind);

}  // namespace sspc
