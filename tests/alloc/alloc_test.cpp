// "A step does not allocate on the heap" (step.hpp: a Stepper owns its
// scratch space, so after the first few calls a step allocates nothing).
//
// This executable replaces every global operator new and delete with
// versions that count the allocations made while counting is on. Each test
// warms a Stepper up on a workload (a few hundred random steps and
// enumerations), then counts over the next random steps and enumerations of
// the same trajectories, and expects zero.
//
// Under -DXPMC_SANITIZE=ON the replacement still takes effect: AddressSanitizer
// intercepts malloc and free (which these operators call) and its own
// operator new is overridden by the executable's. CountingWorks checks it.
//
// To see where an allocation comes from: XPMC_ALLOC_BACKTRACE=1 prints a
// backtrace (glibc backtrace_symbols_fd, raw addresses: pipe them through
// addr2line -Cfpe <exe>) of every counted allocation, or in gdb
// `break xpmc_counted_allocation`.
#include <gtest/gtest.h>

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "corpus.hpp"
#include "workload.hpp"

// ---- counting operator new / delete ------------------------------------------

namespace {

std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_allocations{0};
thread_local bool t_inside = false;

bool backtrace_wanted() {
  if (std::getenv("XPMC_ALLOC_BACKTRACE") == nullptr) return false;
  void* frame[1];
  backtrace(frame, 1);  // loads libgcc_s now, not inside a counted allocation
  return true;
}
const bool g_backtrace = backtrace_wanted();

}  // namespace

// A place for a debugger breakpoint: called on every counted allocation.
extern "C" __attribute__((noinline)) void xpmc_counted_allocation(std::size_t size) {
  asm volatile("" : : "r"(size) : "memory");
  if (g_backtrace && !t_inside) {
    t_inside = true;  // backtrace() may allocate (it loads libgcc_s once)
    void* frames[32];
    const int n = backtrace(frames, 32);
    char line[64];
    const int len = std::snprintf(line, sizeof line, "counted allocation of %zu bytes:\n", size);
    if (write(2, line, static_cast<std::size_t>(len)) < 0) {
    }
    backtrace_symbols_fd(frames, n, 2);
    t_inside = false;
  }
}

namespace {

void note(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    xpmc_counted_allocation(size);
  }
}

void* allocate(std::size_t size) {
  note(size);
  if (size == 0) size = 1;
  for (;;) {
    if (void* p = std::malloc(size)) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void* allocate(std::size_t size, std::align_val_t align) {
  note(size);
  auto a = static_cast<std::size_t>(align);
  if (a < sizeof(void*)) a = sizeof(void*);
  if (size == 0) size = 1;
  for (;;) {
    void* p = nullptr;
    if (posix_memalign(&p, a, size) == 0) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

template <class... A>
void* allocate_nothrow(A... args) noexcept {
  try {
    return allocate(args...);
  } catch (...) {
    return nullptr;
  }
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return allocate_nothrow(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return allocate_nothrow(size); }
void* operator new(std::size_t size, std::align_val_t align) { return allocate(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) { return allocate(size, align); }
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, align);
}

void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

// ---- tests ---------------------------------------------------------------------

namespace {

using namespace xpmc;

/// Counts the allocations made while it lives.
class Counting {
 public:
  Counting() {
    g_allocations.store(0);
    g_counting.store(true);
  }
  ~Counting() { stop(); }
  std::size_t stop() {
    g_counting.store(false);
    return g_allocations.load();
  }
};

struct Workload {
  std::unique_ptr<workload::Runnable> runnable;
  std::string error;
};

const Workload& disperse() {
  static const Workload w = [] {
    Workload w;
    try {
      w.runnable = workload::load_file(workload::disperse_path(::xpmc::testing::corpus_dir()));
    } catch (const std::exception& e) {
      w.error = e.what();
    }
    return w;
  }();
  return w;
}

const Workload& generated() {
  static const Workload w = [] {
    Workload w;
    w.runnable = workload::load_generated();
    return w;
  }();
  return w;
}

/// Random walks of random_step and of enumerate (each going on from a random
/// successor), with the Kilobot distance answers injected before each step
/// where the model has that sensor; restarts from the initial configuration
/// when a run halts or errs. Nothing here allocates once the vectors have
/// their size, so what is counted is the Stepper's.
class Walker {
 public:
  Walker(const model::CompiledModel& m, model::Mode mode, std::uint64_t seed)
      : m_(m), stepper_(m, mode), random_(seed), sensor_(m), cur_(m.initial()), next_(m.initial()) {}

  void random_steps(std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      sensor_.answer(cur_, random_);
      const auto status = stepper_.random_step(cur_, random_, next_, choice_, error_);
      ++stats_[static_cast<int>(status)];
      if (status == model::StepStatus::finished) {
        std::swap(cur_, next_);
      } else {
        cur_ = m_.initial();
      }
    }
  }

  void enumerations(std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      sensor_.answer(cur_, random_);
      const auto status = stepper_.enumerate(cur_);
      ++stats_[static_cast<int>(status)];
      const auto successors = stepper_.successors();
      if (status != model::StepStatus::finished || successors.empty()) {
        cur_ = m_.initial();
        continue;
      }
      successors_ += successors.size();
      const auto& s = successors[random_.below(successors.size())];
      if (s.status == model::StepStatus::finished) {
        cur_.words.assign(s.words.begin(), s.words.end());
      } else {
        cur_ = m_.initial();
      }
    }
  }

  std::string stats() const {
    return "finished " + std::to_string(stats_[0]) + ", halted " + std::to_string(stats_[1]) + ", error " +
           std::to_string(stats_[2]) + (successors_ ? ", successors " + std::to_string(successors_) : std::string());
  }

 private:
  const model::CompiledModel& m_;
  model::Stepper stepper_;
  model::Random random_;
  workload::DistanceSensor sensor_;
  model::Configuration cur_, next_;
  std::vector<model::AgentChoice> choice_;
  model::StepError error_;
  std::size_t stats_[3] = {0, 0, 0};
  std::size_t successors_ = 0;
};

constexpr std::size_t kWarmSteps = 300, kWarmEnumerations = 300;
constexpr std::size_t kSteps = 10'000, kEnumerations = 1'000;

// Mode formal on the generated colony costs about 10 ms a step (Release;
// five times that under the sanitizers): its search for maximal choice sets
// visits every subset of the 16 agents. So it warms up over 100 steps and
// counts over a tenth of the calls; XPMC_ALLOC_FULL=1 runs the full counts
// there too.
bool slow(const model::CompiledModel& m, model::Mode mode) {
  return mode == model::Mode::formal && m.agents().size() >= 16 && std::getenv("XPMC_ALLOC_FULL") == nullptr;
}
std::size_t warm_up(std::size_t n, const model::CompiledModel& m, model::Mode mode) {
  return slow(m, mode) ? 100 : n;
}
std::size_t scaled(std::size_t n, const model::CompiledModel& m, model::Mode mode) {
  return slow(m, mode) ? n / 10 : n;
}

// `allowed` > 0: the workload keeps meeting configurations with more
// maximal choices or successors than any before, so the Stepper may grow its
// storage, geometrically, a bounded number of times.
void expect_no_allocation_in_random_steps(const model::CompiledModel& m, model::Mode mode, std::size_t allowed = 0) {
  Walker walk(m, mode, 1);
  const std::size_t warm = warm_up(kWarmSteps, m, mode), n = scaled(kSteps, m, mode);
  walk.random_steps(warm);
  Counting counting;
  walk.random_steps(n);
  const std::size_t allocations = counting.stop();
  EXPECT_LE(allocations, allowed) << "allocations in " << n << " random steps after " << warm << " ("
                                  << walk.stats() << ")";
  std::printf("[ info     ] %zu + %zu random steps: %s\n", warm, n, walk.stats().c_str());
}

void expect_no_allocation_in_enumerations(const model::CompiledModel& m, model::Mode mode, std::size_t allowed = 0) {
  Walker walk(m, mode, 2);
  const std::size_t warm = warm_up(kWarmEnumerations, m, mode), n = scaled(kEnumerations, m, mode);
  walk.enumerations(warm);
  Counting counting;
  walk.enumerations(n);
  const std::size_t allocations = counting.stop();
  EXPECT_LE(allocations, allowed) << "allocations in " << n << " enumerations after " << warm << " ("
                                  << walk.stats() << ")";
  std::printf("[ info     ] %zu + %zu enumerations: %s\n", warm, n, walk.stats().c_str());
}

// The generated colony is a clean model: no error, no warning.
TEST(Workload, GeneratedColonyLoadsCleanly) {
  const model::SourceFile source("generated.lulu", workload::generated_colony_text());
  const model::LoadResult loaded = model::load(source);
  ASSERT_TRUE(loaded.ok()) << model::render(loaded.diagnostics, source);
  EXPECT_EQ(loaded.diagnostics.warning_count(), 0u) << model::render(loaded.diagnostics, source);
  const auto& m = *generated().runnable->compiled;
  EXPECT_EQ(m.agents().size(), 16u);
  EXPECT_EQ(m.programs().size(), 16u * 40u);
}

TEST(Alloc, CountingWorks) {
  std::size_t counted = 0;
  {
    Counting counting;
    auto p = std::make_unique<int>(1);
    std::vector<double> v(100);
    auto* q = new (std::align_val_t{64}) double[4];
    ::operator delete[](q, std::align_val_t{64});
    counted = counting.stop();
  }
  EXPECT_EQ(counted, 3u);
  EXPECT_EQ(g_allocations.load(), 3u);
  {
    Counting counting;
    auto p = std::make_unique<int>(1);
    counting.stop();
    std::vector<double> v(100);  // not counted: counting stopped
  }
  EXPECT_EQ(g_allocations.load(), 1u);
}

#define XPMC_REQUIRE_DISPERSE()                                        \
  do {                                                                 \
    XPMC_REQUIRE_CORPUS();                                             \
    ASSERT_TRUE(disperse().runnable) << disperse().error;              \
  } while (0)

TEST(Alloc, DisperseLuluRandomStep) {
  XPMC_REQUIRE_DISPERSE();
  expect_no_allocation_in_random_steps(*disperse().runnable->compiled, model::Mode::lulu);
}

TEST(Alloc, DisperseFormalRandomStep) {
  XPMC_REQUIRE_DISPERSE();
  expect_no_allocation_in_random_steps(*disperse().runnable->compiled, model::Mode::formal);
}

TEST(Alloc, DisperseLuluEnumerate) {
  XPMC_REQUIRE_DISPERSE();
  expect_no_allocation_in_enumerations(*disperse().runnable->compiled, model::Mode::lulu);
}

TEST(Alloc, DisperseFormalEnumerate) {
  XPMC_REQUIRE_DISPERSE();
  expect_no_allocation_in_enumerations(*disperse().runnable->compiled, model::Mode::formal);
}

TEST(Alloc, GeneratedLuluRandomStep) {
  expect_no_allocation_in_random_steps(*generated().runnable->compiled, model::Mode::lulu);
}

// Mode formal on this colony meets configurations with ever more maximal
// choice sets (some over 2 000): the Stepper grows that storage, doubling
// it, so a long run allocates a handful of times (1 in 1 000 steps here),
// never once per step; GeneratedFormalRevisited shows a revisit allocates
// nothing.
TEST(Alloc, GeneratedFormalRandomStepAllocatesOnlyToGrow) {
  expect_no_allocation_in_random_steps(*generated().runnable->compiled, model::Mode::formal, 8);
}

TEST(Alloc, GeneratedLuluEnumerate) {
  expect_no_allocation_in_enumerations(*generated().runnable->compiled, model::Mode::lulu);
}

// Likewise for the successors of an enumeration (from 2 to over 1 000 per
// step here): the result storage and its hash table double when a
// configuration has more successors than any before (11 allocations in 100
// enumerations after 100; it was one per new successor slot before the
// storage became flat).
TEST(Alloc, GeneratedFormalEnumerateAllocatesOnlyToGrow) {
  expect_no_allocation_in_enumerations(*generated().runnable->compiled, model::Mode::formal, 24);
}

// What does hold there: once a Stepper has met a configuration, stepping
// from it again allocates nothing (the growth above is the only allocation).
TEST(Alloc, GeneratedFormalRevisited) {
  const model::CompiledModel& m = *generated().runnable->compiled;
  const auto stream = workload::trajectory_stream(m, model::Mode::formal, 20, 3);
  model::Stepper stepper(m, model::Mode::formal);
  model::Random random(4);
  model::Configuration to = m.initial();
  std::vector<model::AgentChoice> choice;
  model::StepError error;
  for (const auto& c : stream) {
    stepper.enumerate(c);
    stepper.random_step(c, random, to, choice, error);
  }
  std::size_t successors = 0;
  Counting counting;
  for (const auto& c : stream) {
    stepper.enumerate(c);
    successors += stepper.successors().size();
    stepper.random_step(c, random, to, choice, error);
  }
  EXPECT_EQ(counting.stop(), 0u);
  std::printf("[ info     ] %zu configurations stepped from twice, %zu successors\n", stream.size(), successors);
}

}  // namespace
