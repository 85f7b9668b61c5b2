#include "xpmc/explorer/state_store.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

// Packed states are read back as little-endian 64-bit words.
static_assert(std::endian::native == std::endian::little, "the state codec assumes a little-endian machine");

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace xpmc::explorer {

StateCodec::StateCodec(std::span<const WordDomain> domains, std::uint32_t count_bound)
    : words_(static_cast<std::uint32_t>(domains.size())) {
  for (std::uint32_t w = 0; w < words_; ++w) {
    const WordDomain& d = domains[w];
    Field f{w, bits_, 0, d.max};
    if (d.unbounded_count) {
      f.max = count_bound;
      f.unbounded = true;
    } else if (!d.values.empty()) {
      if (d.values.size() == 1 && d.values.front() == 0) {
        zero_words_.push_back(w);
        continue;
      }
      Table t;
      t.values = d.values;
      t.code.assign(std::size_t{d.values.back()} + 1, ~0u);
      for (std::uint32_t i = 0; i < d.values.size(); ++i) t.code[d.values[i]] = i;
      f.max = d.values.back();
      f.table = static_cast<std::int32_t>(tables_.size());
      f.width = static_cast<std::uint32_t>(std::bit_width(d.values.size() - 1));
      tables_.push_back(std::move(t));  // a single value takes no bit, but is still checked
    }
    if (f.table < 0) {
      if (f.max == 0) {
        zero_words_.push_back(w);
        continue;
      }
      f.width = static_cast<std::uint32_t>(std::bit_width(f.max));
    }
    bits_ += f.width;
    fields_.push_back(f);
  }
  bytes_ = (bits_ + 7) / 8;
}

StateCodec::PackResult StateCodec::pack(std::span<const std::uint32_t> words, std::byte* out,
                                        std::uint32_t& word) const {
  // The words that must be 0, checked together first.
  std::uint32_t any = 0;
  for (std::uint32_t w : zero_words_) any |= words[w];
  if (any != 0) {
    for (std::uint32_t w : zero_words_) {
      if (words[w] != 0) {
        word = w;
        return PackResult::outside_domain;
      }
    }
  }
  // Bits gather in 64-bit words on the stack (one store each at the end,
  // rather than a read-modify-write of `out` per field).
  constexpr std::uint32_t kStackWords = 64;
  std::uint64_t stack[kStackWords + 1];
  std::vector<std::uint64_t> heap;
  const std::uint32_t n64 = (bits_ + 63) / 64 + 1;
  std::uint64_t* acc = stack;
  if (n64 > kStackWords + 1) {
    heap.assign(n64, 0);
    acc = heap.data();
  } else {
    std::fill(stack, stack + n64, 0);
  }
  for (const Field& f : fields_) {
    std::uint32_t v = words[f.word];
    if (v > f.max) {
      word = f.word;
      return f.unbounded ? PackResult::count_exceeded : PackResult::outside_domain;
    }
    if (f.table >= 0) {
      v = tables_[static_cast<std::size_t>(f.table)].code[v];
      if (v == ~0u) {
        word = f.word;
        return PackResult::outside_domain;
      }
    }
    const std::uint32_t at = f.offset >> 6, shift = f.offset & 63;
    acc[at] |= std::uint64_t{v} << shift;
    if (shift + f.width > 64) acc[at + 1] |= std::uint64_t{v} >> (64 - shift);
  }
  std::memcpy(out, acc, bytes_);
  std::memset(out + bytes_, 0, 8);
  return PackResult::ok;
}

void StateCodec::unpack(const std::byte* in, std::span<std::uint32_t> words) const {
  for (std::uint32_t w : zero_words_) words[w] = 0;
  for (const Field& f : fields_) {
    std::uint32_t v = 0;
    if (f.width != 0) {
      std::uint64_t chunk;
      std::memcpy(&chunk, in + (f.offset >> 3), 8);
      v = static_cast<std::uint32_t>((chunk >> (f.offset & 7)) & ((std::uint64_t{1} << f.width) - 1));
    }
    words[f.word] = f.table >= 0 ? tables_[static_cast<std::size_t>(f.table)].values[v] : v;
  }
}

StateStore::StateStore(std::uint32_t state_bytes) : state_bytes_(state_bytes) { slots_.resize(64); }

std::uint64_t StateStore::hash(const std::byte* packed, std::uint32_t bytes) noexcept {
  return XXH3_64bits(packed, bytes);
}

std::size_t StateStore::memory_bytes() const noexcept {
  // The arena's blocks are counted as far as states fill them: the rest of
  // the newest block is reserved address space that no page backs yet.
  return std::size_t{size_} * state_bytes_ + 8 * blocks_.size() + slots_.size() * sizeof(Slot);
}

void StateStore::grow() {
  std::vector<Slot> old(slots_.size() * 2);
  old.swap(slots_);
  const std::size_t mask = slots_.size() - 1;
  for (const Slot& s : old) {
    if (s.index_plus_one == 0) continue;
    std::size_t pos = home(s.tag);
    while (slots_[pos].index_plus_one != 0) pos = (pos + 1) & mask;
    slots_[pos] = s;
  }
}

std::uint32_t StateStore::find(const std::byte* packed) const {
  const auto tag = static_cast<std::uint32_t>(hash(packed, state_bytes_) >> 32);
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t pos = home(tag);; pos = (pos + 1) & mask) {
    const Slot& s = slots_[pos];
    if (s.index_plus_one == 0) return kNone;
    if (s.tag == tag && std::memcmp(state(s.index_plus_one - 1), packed, state_bytes_) == 0) return s.index_plus_one - 1;
  }
}

StateStore::Insert StateStore::insert(const std::byte* packed) {
  // Grow at a load of 3/4: linear probing stays short, and the tags keep
  // almost every probe that fails from touching the arena.
  if (std::size_t{size_} + 1 > slots_.size() / 4 * 3) grow();
  if (size_ >= max_states()) throw std::length_error("state store full");
  const auto tag = static_cast<std::uint32_t>(hash(packed, state_bytes_) >> 32);
  const std::size_t mask = slots_.size() - 1;
  std::size_t pos = home(tag);
  for (;; pos = (pos + 1) & mask) {
    const Slot& s = slots_[pos];
    if (s.index_plus_one == 0) break;
    if (s.tag == tag && std::memcmp(state(s.index_plus_one - 1), packed, state_bytes_) == 0) {
      return {s.index_plus_one - 1, false};
    }
  }
  const std::uint32_t index = size_;
  const Place p = place(index);
  if (p.block == blocks_.size()) {
    // 8 bytes of slack: unpacking reads whole 64-bit words.
    const std::size_t bytes = std::size_t{state_bytes_} * (kFirstBlock << p.block) + 8;
    // not make_unique: it would zero the block, touching every page now
    blocks_.push_back(std::unique_ptr<std::byte[]>(new std::byte[bytes]));
  }
  std::byte* at = blocks_[p.block].get() + p.offset * state_bytes_;
  std::memcpy(at, packed, state_bytes_);
  slots_[pos] = {index + 1, tag};
  ++size_;
  return {index, true};
}

}  // namespace xpmc::explorer
