#include "core/design_key.h"

#include <bit>

#include "core/engine_version_data.h"
#include "core/json_writer.h"

namespace bikestab {

namespace {

// splitmix64's finaliser: every input bit moves every output bit.
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void append_number(std::string& out, double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  out += kNumberMark;
  for (int b = 0; b < 8; ++b) out += static_cast<char>(bits >> (8 * b) & 0xff);
}

// Appends each piece (appending also avoids GCC 12's false -Wrestrict on "literal" + string).
template <class... Pieces>
void append(std::string& out, const Pieces&... pieces) {
  (out.append(std::string_view(pieces)), ...);
}

std::string_view name_of(const Params&, std::size_t i) {
  return kParamNames[i];
}
std::string_view name_of(const multibody::SevillaParams&, std::size_t i) {
  return multibody::kSevillaNames[i];
}

}  // namespace

std::string_view engine_version() {
  return BIKESTAB_ENGINE_VERSION;
}

StoreKey design_key(std::string_view kind, const Design& d, std::span<const double> extra) {
  StoreKey key{{}, 0};
  std::string& t = key.bytes;
  t.reserve(400 + 9 * extra.size());
  append(t, "bikestab result v3\nengine ", engine_version(), "\nkind ", kind, "\nmodel ", model_name(d.model),
         "\nparametrisation ", parametrisation_name(d.bicycle.parametrisation()), "\n");
  std::visit(
      [&](const auto& p) {
        for (std::size_t i = 0; i < p.kCount; ++i) {
          append(t, name_of(p, i), " ");
          append_number(t, p[i]);
          t += '\n';
        }
      },
      d.bicycle.params);
  if (!extra.empty()) {
    t += "extra";
    for (const double v : extra) {
      t += ' ';
      append_number(t, v);
    }
    t += "\n";
  }
  key.hash = key_hash(t);
  return key;
}

std::uint64_t key_hash(std::string_view key) {
  // Eight bytes at a time, little-endian whatever the host, each word mixed before it is folded
  // in (the words are independent, so the multiplications overlap).
  auto word = [&](std::size_t i, std::size_t n) {
    std::uint64_t w = 0;
    for (std::size_t b = 0; b < n; ++b) w |= std::uint64_t{static_cast<unsigned char>(key[i + b])} << (8 * b);
    return w;
  };
  std::uint64_t h = 0x243f6a8885a308d3ULL ^ key.size();
  std::size_t i = 0;
  for (; i + 8 <= key.size(); i += 8) h = (h ^ mix64(word(i, 8))) * 0x9e3779b97f4a7c15ULL;
  if (i < key.size()) h = (h ^ mix64(word(i, key.size() - i) ^ 0xff)) * 0x9e3779b97f4a7c15ULL;
  return mix64(h);
}

std::string key_text(std::string_view key) {
  std::string out;
  out.reserve(key.size() + key.size() / 2);
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (key[i] != kNumberMark || i + 8 >= key.size()) {
      out += key[i];
      continue;
    }
    std::uint64_t bits = 0;
    for (int b = 0; b < 8; ++b) bits |= std::uint64_t{static_cast<unsigned char>(key[i + 1 + b])} << (8 * b);
    append_shortest(out, std::bit_cast<double>(bits));
    i += 8;
  }
  return out;
}

}  // namespace bikestab
