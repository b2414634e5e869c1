// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/model_state.hpp"

#include <cstdint>
#include <cstring>
#include <type_traits>

namespace sspc {

namespace {

// The format: the magic, then the fields below in order, each in the writing machine's byte
// order (the order mark says which), then an FNV-1a hash of everything before it, so that a
// truncated or damaged file is refused instead of loading wrong weights.
constexpr char kMagic[8] = {'S', 'S', 'P', 'C', 'M', 'S', 'T', '2'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;

std::uint64_t fnv1a(std::string_view bytes) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

struct Writer {
    std::string out;
    template <class T>
    void put(T v) {
        static_assert(std::is_trivially_copyable_v<T>);
        out.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void put(const std::vector<float>& v) {
        put(std::uint64_t(v.size()));
        out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    }
};

struct Reader {
    std::string_view in;
    bool ok = true;
    template <class T>
    T get() {
        T v{};
        if (in.size() < sizeof v) return ok = false, v;
        std::memcpy(&v, in.data(), sizeof v);
        in.remove_prefix(sizeof v);
        return v;
    }
    std::vector<float> get_floats() {
        const std::uint64_t n = get<std::uint64_t>();
        if (!ok || n > in.size() / sizeof(float)) return ok = false, std::vector<float>{};
        std::vector<float> v(n);
        if (n) std::memcpy(v.data(), in.data(), n * sizeof(float));  // empty: data() may be null
        in.remove_prefix(n * sizeof(float));
        return v;
    }
};

}  // namespace

std::string ModelState::describe() const {
    std::string f;
    for (auto [on, name] : {std::pair{albedo, "albedo"}, std::pair{normal, "normal"},
                            std::pair{visibility, "visibility"}, std::pair{depth, "depth"}})
        if (on) f += (f.empty() ? "" : "+") + std::string(name);
    return std::string("setting ") + setting_name(setting) + ", window " + std::to_string(window) +
           ", " + std::to_string(hidden_layers) + "x" + std::to_string(hidden_width) +
           " network, " + (f.empty() ? "no features" : f);
}

std::string model_state_bytes(const ModelState& s) {
    Writer w;
    w.out.append(kMagic, sizeof kMagic);
    w.put(kByteOrderMark);
    w.put(std::int32_t(s.setting));
    for (int v :
         {s.window, s.hidden_layers, s.hidden_width, s.network_inputs, s.network_outputs, s.frames})
        w.put(std::int32_t(v));
    w.put(std::uint8_t((s.albedo ? 1 : 0) | (s.normal ? 2 : 0) | (s.visibility ? 4 : 0) |
                       (s.depth ? 8 : 0)));
    w.put(std::int64_t(s.adam_steps));
    w.put(s.parameters);
    w.put(s.adam_m);
    w.put(s.adam_v);
    w.put(std::int32_t(s.history_width));
    w.put(std::int32_t(s.history_height));
    w.put(s.history);
    w.put(fnv1a(w.out));
    return w.out;
}

std::optional<ModelState> parse_model_state(std::string_view bytes, std::string* error) {
    auto fail = [&](const char* why) -> std::optional<ModelState> {
        if (error) *error = why;
        return std::nullopt;
    };
    if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
        return fail(bytes.size() >= sizeof kMagic && bytes.substr(0, 7) == "SSPCMST"
                        ? "an sspc model state of another version (this is SSPCMST2): save it "
                          "again with this version"
                        : "not an sspc model state (no SSPCMST2 header)");
    if (bytes.size() < sizeof kMagic + sizeof kByteOrderMark + sizeof(std::uint64_t))
        return fail("truncated sspc model state");
    Reader r{bytes.substr(sizeof kMagic, bytes.size() - sizeof kMagic - sizeof(std::uint64_t))};
    if (r.get<std::uint32_t>() != kByteOrderMark)
        return fail("sspc model state written on a machine of the other byte order");
    std::uint64_t stored = 0;
    std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
    if (stored != fnv1a(bytes.substr(0, bytes.size() - sizeof stored)))
        return fail("damaged or truncated sspc model state (checksum mismatch)");
    ModelState s;
    const std::int32_t setting = r.get<std::int32_t>();
    if (setting < 0 || setting > int(Setting::D)) return fail("bad setting in sspc model state");
    s.setting = Setting(setting);
    for (int* v : {&s.window, &s.hidden_layers, &s.hidden_width, &s.network_inputs,
                   &s.network_outputs, &s.frames})
        *v = r.get<std::int32_t>();
    const std::uint8_t features = r.get<std::uint8_t>();
    s.albedo = features & 1, s.normal = features & 2, s.visibility = features & 4;
    s.depth = features & 8;
    s.adam_steps = r.get<std::int64_t>();
    s.parameters = r.get_floats();
    s.adam_m = r.get_floats();
    s.adam_v = r.get_floats();
    s.history_width = r.get<std::int32_t>();
    s.history_height = r.get<std::int32_t>();
    s.history = r.get_floats();
    if (!r.ok || !r.in.empty()) return fail("malformed sspc model state (sizes do not add up)");
    if (s.adam_m.size() != s.parameters.size() || s.adam_v.size() != s.parameters.size())
        return fail("malformed sspc model state (Adam's moments and the weights differ in size)");
    if (s.history_width < 0 || s.history_height < 0 ||
        s.history.size() != 4 * size_t(s.history_width) * size_t(s.history_height))
        return fail("malformed sspc model state (the history's size)");
    return s;
}

}  // namespace sspc
