// SPDX-License-Identifier: GPL-3.0-or-later
// Stopping a long OIIO read or write when the caller cancels: OIIO calls a ProgressCallback
// between blocks of scanlines on the calling thread, and a true return stops it, but the read
// or write then still reports success; StopAsker remembers that it stopped it.
#pragma once

#include <OpenImageIO/imageio.h>

#include <functional>

namespace sspc::oiio {

/// Pass `callback()` and `this` to an OIIO read_image()/write_image(); afterwards `stopped`
/// says whether `keep_going` (asked at every block; empty: never stops) stopped it.
struct StopAsker {
    const std::function<bool()>& keep_going;
    bool stopped = false;

    OIIO::ProgressCallback callback() const { return keep_going ? &ask : nullptr; }

  private:
    static bool ask(void* self, float /*portion_done*/) {
        auto* a = static_cast<StopAsker*>(self);
        a->stopped = a->stopped || !a->keep_going();
        return a->stopped;
    }
};

}  // namespace sspc::oiio
