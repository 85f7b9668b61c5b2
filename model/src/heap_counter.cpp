// The counting allocator (heap.hpp): the global operator new and delete,
// replaced. Each block is counted at its usable size (what malloc gave),
// read again when it is freed, so that the count is exact whichever delete
// (sized or not) frees it. An allocation past the limit throws
// heap::LimitReached, or returns nullptr from the nothrow forms.
//
// Link it only into executables (the target xpmc::heap_counter is an
// object library): a replacement of operator new belongs to the program.
// Under AddressSanitizer the replacement still takes effect: the sanitizer
// intercepts the malloc and free that these call.
#include <malloc.h>

#include <cstdlib>
#include <new>

#include "xpmc/model/heap.hpp"

namespace {

namespace heap = xpmc::model::heap;

[[noreturn]] void refuse() { throw heap::LimitReached(); }

void* counted(void* p) noexcept {
  if (p == nullptr) return nullptr;
  if (!heap::detail::allocated(malloc_usable_size(p))) {
    std::free(p);
    return nullptr;
  }
  return p;
}

void release(void* p) noexcept {
  if (p == nullptr) return;
  heap::detail::released(malloc_usable_size(p));
  std::free(p);
}

// nullptr: the limit refused it (limited) or the system has no memory.
void* try_allocate(std::size_t size, std::size_t align, bool& limited) noexcept {
  limited = false;
  if (size == 0) size = 1;
  for (;;) {
    void* p = nullptr;
    if (align <= alignof(std::max_align_t)) {
      p = std::malloc(size);
    } else if (posix_memalign(&p, align, size) != 0) {
      p = nullptr;
    }
    if (p != nullptr) {
      if (counted(p) != nullptr) return p;
      limited = true;
      return nullptr;
    }
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) return nullptr;
    handler();  // may throw
  }
}

void* allocate(std::size_t size, std::size_t align) {
  bool limited = false;
  if (void* p = try_allocate(size, align, limited)) return p;
  if (limited) refuse();
  throw std::bad_alloc();
}

void* allocate_nothrow(std::size_t size, std::size_t align) noexcept {
  bool limited = false;
  try {
    return try_allocate(size, align, limited);
  } catch (...) {  // a new_handler's bad_alloc
    return nullptr;
  }
}

constexpr std::size_t kPlain = alignof(std::max_align_t);
std::size_t to_size(std::align_val_t a) { return static_cast<std::size_t>(a); }

}  // namespace

void* operator new(std::size_t size) { return allocate(size, kPlain); }
void* operator new[](std::size_t size) { return allocate(size, kPlain); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return allocate_nothrow(size, kPlain); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return allocate_nothrow(size, kPlain); }
void* operator new(std::size_t size, std::align_val_t a) { return allocate(size, to_size(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocate(size, to_size(a)); }
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, to_size(a));
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, to_size(a));
}

void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { release(p); }
