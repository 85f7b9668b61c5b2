// The process's heap, counted: what `--max-memory` limits.
//
// An executable that links the counting allocator (the target
// xpmc::heap_counter: replacements of the global operator new and delete)
// counts every byte it holds through them, whoever allocates: the
// model's expansion, the search, the property checks' working sets, the
// comparison's LTSs, the drawings. A limit set here then bounds them all:
//
// - the long loops poll over() (a relaxed load) and stop cleanly at the
//   limit, saying which limit ended them;
// - an allocation that would take the count past the limit plus a fixed
//   reserve (kReserve) is refused by throwing LimitReached (a
//   std::bad_alloc), so that no single step of work (one table growth, one
//   working set) can run far past it between polls. What catches it
//   reports the work it stopped as inconclusive. The reserve is also the
//   room of what follows the work: the report of what was found, its
//   traces, its JSON document.
//
// The process's peak resident set thus stays under the limit plus a
// constant: the reserve, the code and the libraries' own (uncounted) data
// (docs/cli.md, "Memory"). Without the counting allocator, counting() is
// false, live() 0, and nothing is limited here.
#pragma once

#include <cstddef>
#include <new>

namespace xpmc::model::heap {

/// How far past the limit an allocation may take the count before it is
/// refused: the room of what reports the work the limit stopped.
inline constexpr std::size_t kReserve = std::size_t{16} << 20;

/// Thrown by operator new in place of an allocation past the limit and
/// the reserve.
class LimitReached : public std::bad_alloc {
 public:
  const char* what() const noexcept override { return "the --max-memory limit was reached"; }
};

/// True when this executable counts its heap (links xpmc::heap_counter).
bool counting() noexcept;
/// Bytes held through operator new now, and at most so far.
std::size_t live() noexcept;
std::size_t peak() noexcept;

/// Sets the limit (bytes; 0: none) and clears reached(). The peak restarts
/// from what is held now.
void set_limit(std::size_t bytes) noexcept;
std::size_t limit() noexcept;
/// True once an allocation was refused, or while more than the limit is
/// held: what the loops poll.
bool over() noexcept;
/// True once an allocation was refused since set_limit.
bool reached() noexcept;

/// Sets a limit for its lifetime and restores the previous one after.
class LimitScope {
 public:
  explicit LimitScope(std::size_t bytes) noexcept;
  ~LimitScope();
  LimitScope(const LimitScope&) = delete;
  LimitScope& operator=(const LimitScope&) = delete;

 private:
  std::size_t previous_;
};

namespace detail {
// The counting allocator's side (heap_counter.cpp): the first call marks
// the heap as counted. allocated() returns false when `bytes` more would
// pass the limit (nothing is then counted: the caller throws).
bool allocated(std::size_t bytes) noexcept;
void released(std::size_t bytes) noexcept;
}  // namespace detail

}  // namespace xpmc::model::heap
