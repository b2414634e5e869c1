// SPDX-License-Identifier: GPL-3.0-or-later
#include "layer_states.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

namespace sspc::file_route {

namespace {

// The container adds only framing: each state carries its own version and checksum.
constexpr char kMagic[16] = {'S', 'S', 'P', 'C', ' ', 'L', 'A', 'Y',
                             'E', 'R', 'S', 'T', 'A', 'T', 'E', '1'};

template <class T>
void put(std::string& out, T v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
bool take(std::string_view& in, T& v) {
    if (in.size() < sizeof v) return false;
    std::memcpy(&v, in.data(), sizeof v);
    in.remove_prefix(sizeof v);
    return true;
}

bool take_text(std::string_view& in, std::string_view& text, std::uint64_t size) {
    if (in.size() < size) return false;
    text = in.substr(0, size);
    in.remove_prefix(size);
    return true;
}

}  // namespace

const sspc::ModelState* LayerStates::find(std::string_view view_layer) const {
    for (const auto& [name, state] : layers)
        if (name == view_layer) return &state;
    return nullptr;
}

std::string LayerStates::names() const {
    std::string s;
    for (const auto& entry : layers) s += (s.empty() ? "'" : ", '") + entry.first + "'";
    return s;
}

std::string layer_states_bytes(const LayerStates& states) {
    std::string out(kMagic, sizeof kMagic);
    put(out, std::uint32_t(states.layers.size()));
    for (const auto& [name, state] : states.layers) {
        const std::string bytes = sspc::model_state_bytes(state);
        put(out, std::uint32_t(name.size()));
        out += name;
        put(out, std::uint64_t(bytes.size()));
        out += bytes;
    }
    return out;
}

bool read_layer_states(const std::string& path, LayerStates& states, std::string& error) {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        error = path + ": cannot open the state file (" + std::strerror(errno) + ")";
        return false;
    }
    const std::string bytes((std::istreambuf_iterator<char>(file)), {});
    std::string_view in(bytes);
    if (in.size() < sizeof kMagic || std::memcmp(in.data(), kMagic, sizeof kMagic) != 0) {
        error = path + ": not an sspc state file (one --save-state writes)";
        return false;
    }
    in.remove_prefix(sizeof kMagic);
    LayerStates read;
    std::uint32_t count = 0;
    bool ok = take(in, count);
    for (std::uint32_t i = 0; ok && i < count; ++i) {
        std::uint32_t name_size = 0;
        std::uint64_t size = 0;
        std::string_view name, state;
        ok = take(in, name_size) && take_text(in, name, name_size) && take(in, size) &&
             take_text(in, state, size);
        if (!ok) break;
        std::string why;
        std::optional<sspc::ModelState> parsed = sspc::parse_model_state(state, &why);
        if (!parsed) {
            error = path + ": view layer '" + std::string(name) + "': " + why;
            return false;
        }
        read.layers.emplace_back(std::string(name), std::move(*parsed));
    }
    if (!ok || !in.empty()) {
        error = path + ": truncated or damaged sspc state file";
        return false;
    }
    states = std::move(read);
    return true;
}

}  // namespace sspc::file_route
