// SPDX-License-Identifier: GPL-3.0-or-later
// The render passes of one half (one seed) of a frame, as ImageBufs owned by the caller.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <array>

#include "sspc/buffer_kind.hpp"

namespace sspc::oiio {

/// Pointers to the caller's buffers of one seed, by kind; absent optional kinds are nullptr.
/// Noisy and denoised are required. Any pixel type and channel layout is accepted: channels
/// are chosen by name (channel_role(), channel_selection.hpp): R G B for the colours and
/// albedo (alpha A of the noisy image is carried over), X Y Z (or R G B) for the normal, one
/// channel for visibility (e.g. AO's R) and depth (Z).
struct PassBuffers {
    std::array<const OIIO::ImageBuf*, kBufferKinds> by_kind{};

    const OIIO::ImageBuf*& operator[](BufferKind kind) { return by_kind[size_t(kind)]; }
    const OIIO::ImageBuf* operator[](BufferKind kind) const { return by_kind[size_t(kind)]; }
};

}  // namespace sspc::oiio
