// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/buffer_kind.hpp"

namespace sspc {

std::string_view buffer_kind_name(BufferKind kind) {
    static constexpr std::array<std::string_view, kBufferKinds> kNames = {
        "noisy", "denoised", "albedo", "normal", "visibility", "depth"};
    return kNames[size_t(kind)];
}

int buffer_kind_channels(BufferKind kind) {
    return kind == BufferKind::Visibility || kind == BufferKind::Depth ? 1 : 3;
}

bool buffer_kind_required(BufferKind kind) {
    return kind == BufferKind::Noisy || kind == BufferKind::Denoised;
}

std::string buffer_name(Half half, BufferKind kind) {
    return std::string(buffer_kind_name(kind)) + (half == Half::A ? "_a" : "_b");
}

}  // namespace sspc
