// Compact state vectors and the hashed store that holds them.
//
// A StateCodec packs a state's words into the fewest bits their domains
// need (a word that is always 0 takes none; an agent's object takes the
// bits to number the objects that agent can hold), so a stored state is a
// fixed number of bytes. A StateStore keeps those bytes in an arena of
// fixed-size blocks and finds them through an open-addressing table of
// (index, hash tag) slots with linear probing; growing the table reads only
// the tags, never the states.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "xpmc/explorer/system.hpp"

namespace xpmc::explorer {

class StateCodec {
 public:
  /// `count_bound` is the largest value an unbounded count may take.
  StateCodec(std::span<const WordDomain> domains, std::uint32_t count_bound);

  std::uint32_t word_count() const noexcept { return words_; }
  std::uint32_t bits() const noexcept { return bits_; }
  std::uint32_t bytes() const noexcept { return bytes_; }

  enum class PackResult : std::uint8_t {
    ok,
    count_exceeded,  // an unbounded count is past the count bound
    outside_domain,  // a word is outside its domain: the domain analysis was wrong (internal error)
  };
  /// Packs `words` into `out` (bytes() bytes). On failure `word` names the
  /// offending word and `out` is unspecified.
  PackResult pack(std::span<const std::uint32_t> words, std::byte* out, std::uint32_t& word) const;
  void unpack(const std::byte* in, std::span<std::uint32_t> words) const;

 private:
  struct Field {
    std::uint32_t word;
    std::uint32_t offset;  // bit offset in the packed state
    std::uint32_t width;   // 1..32
    std::uint32_t max;     // the largest value (or, with a table, the largest raw value)
    std::int32_t table = -1;  // index into tables_ when the domain lists its values
    bool unbounded = false;
  };
  std::uint32_t words_ = 0;
  std::uint32_t bits_ = 0;
  std::uint32_t bytes_ = 0;
  std::vector<Field> fields_;
  std::vector<std::uint32_t> zero_words_;  // words that must be 0
  struct Table {
    std::vector<std::uint32_t> code;    // raw value -> code, or ~0 when not in the domain
    std::vector<std::uint32_t> values;  // code -> raw value
  };
  std::vector<Table> tables_;
};

class StateStore {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;

  explicit StateStore(std::uint32_t state_bytes);

  struct Insert {
    std::uint32_t index;
    bool inserted;
  };
  /// Finds `packed` (state_bytes() bytes) or adds it with the next index.
  Insert insert(const std::byte* packed);
  /// The index of `packed`, or kNone.
  std::uint32_t find(const std::byte* packed) const;
  const std::byte* state(std::uint32_t index) const noexcept {
    const Place p = place(index);
    return blocks_[p.block].get() + p.offset * state_bytes_;
  }
  std::uint32_t size() const noexcept { return size_; }
  std::uint32_t state_bytes() const noexcept { return state_bytes_; }
  /// Bytes held: the states in the arena and the table.
  std::size_t memory_bytes() const noexcept;
  /// The bytes the table would take after the growth that the next new
  /// state triggers, or 0 when it would not grow.
  std::size_t growth_bytes() const noexcept {
    return std::size_t{size_} + 1 > slots_.size() / 4 * 3 ? slots_.size() * 2 * sizeof(Slot) : 0;
  }
  /// The largest number of states the store can index.
  static constexpr std::uint32_t max_states() noexcept { return kNone - 1; }

  static std::uint64_t hash(const std::byte* packed, std::uint32_t bytes) noexcept;

 private:
  // Block k of the arena holds kFirstBlock << k states, so a small model
  // takes little memory and a large one few blocks; no state ever moves.
  static constexpr std::uint64_t kFirstBlock = 1024;
  struct Place {
    std::uint32_t block;
    std::size_t offset;  // in states
  };
  static Place place(std::uint32_t index) noexcept {
    const std::uint64_t q = index / kFirstBlock + 1;
    const auto k = static_cast<std::uint32_t>(std::bit_width(q) - 1);
    return {k, static_cast<std::size_t>(index - kFirstBlock * ((std::uint64_t{1} << k) - 1))};
  }
  struct Slot {
    std::uint32_t index_plus_one = 0;  // 0: empty
    std::uint32_t tag = 0;             // the hash's high 32 bits; the slot position derives from it
  };
  std::size_t home(std::uint32_t tag) const noexcept {
    return static_cast<std::size_t>((std::uint64_t{tag} * slots_.size()) >> 32);
  }
  void grow();

  std::uint32_t state_bytes_;
  std::uint32_t size_ = 0;
  std::vector<std::unique_ptr<std::byte[]>> blocks_;
  std::vector<Slot> slots_;
};

}  // namespace xpmc::explorer
