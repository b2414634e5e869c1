// The render passes of one half (one seed) of a frame, as ImageBufs owned by the caller.
#pragma once

#include <OpenImageIO/imagebuf.h>

namespace sspc::oiio {

/// Pointers to the caller's buffers of one seed; optional kinds are nullptr. Any pixel type and
/// channel layout is accepted: channels are chosen by name (see channel_selection.hpp).
struct PassBuffers {
    const OIIO::ImageBuf* noisy = nullptr;       ///< required: y, R G B (alpha A is carried over)
    const OIIO::ImageBuf* denoised = nullptr;    ///< required: z = D(y), R G B
    const OIIO::ImageBuf* albedo = nullptr;      ///< optional: R G B
    const OIIO::ImageBuf* normal = nullptr;      ///< optional: X Y Z (or R G B)
    const OIIO::ImageBuf* visibility = nullptr;  ///< optional: one channel (e.g. AO's R)
    const OIIO::ImageBuf* depth = nullptr;       ///< optional: Z (network input only)
};

}  // namespace sspc::oiio
