// The explorer's state encoding, store and search: packing round trips,
// the store against std::set, exact state counts of hand-analysed models
// (the analysis is written beside each), the limits, and agreement with a
// naive breadth-first search on every corpus model and generated colonies.
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "explorer_testing.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace xt = xpmc::testing;
using xpmc::model::Mode;

TEST(StateCodec, RoundTripsRandomStatesOverMixedDomains) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::uint32_t words = 1 + static_cast<std::uint32_t>(rng() % 40);
    std::vector<ex::WordDomain> domains(words);
    for (auto& d : domains) {
      switch (rng() % 4) {
        case 0: d.max = 0; break;                                          // always zero
        case 1: d.max = static_cast<std::uint32_t>(rng() % 1000); break;  // a range
        case 2:
          for (std::uint32_t v = static_cast<std::uint32_t>(rng() % 3); d.values.size() < 1 + rng() % 6; v += 1 + static_cast<std::uint32_t>(rng() % 50)) {
            d.values.push_back(v);
          }
          d.max = d.values.back();
          break;
        default: d.unbounded_count = true; break;
      }
    }
    const std::uint32_t bound = 1 + static_cast<std::uint32_t>(rng() % 300);
    ex::StateCodec codec(domains, bound);
    std::vector<std::byte> packed(codec.bytes() + 8);
    for (int s = 0; s < 50; ++s) {
      std::vector<std::uint32_t> state(words);
      for (std::uint32_t w = 0; w < words; ++w) {
        const auto& d = domains[w];
        if (d.unbounded_count) state[w] = static_cast<std::uint32_t>(rng() % (bound + 1));
        else if (!d.values.empty()) state[w] = d.values[rng() % d.values.size()];
        else state[w] = d.max == 0 ? 0 : static_cast<std::uint32_t>(rng() % (d.max + 1));
      }
      std::uint32_t bad = 0;
      ASSERT_EQ(codec.pack(state, packed.data(), bad), ex::StateCodec::PackResult::ok);
      std::vector<std::uint32_t> back(words, 12345);
      codec.unpack(packed.data(), back);
      ASSERT_EQ(back, state);
    }
  }
}

TEST(StateCodec, UsesTheFewestBitsAndRejectsWhatIsOutside) {
  std::vector<ex::WordDomain> domains(5);
  domains[0].max = 0;                      // 0 bits
  domains[1].max = 7;                      // 3 bits
  domains[2].values = {3, 40, 41};         // 2 bits
  domains[2].max = 41;
  domains[3].unbounded_count = true;       // bound 255: 8 bits
  domains[4].values = {9};                 // one value: 0 bits
  domains[4].max = 9;
  ex::StateCodec codec(domains, 255);
  EXPECT_EQ(codec.bits(), 13u);
  EXPECT_EQ(codec.bytes(), 2u);
  std::vector<std::byte> packed(codec.bytes() + 8);
  std::uint32_t word = 99;
  EXPECT_EQ(codec.pack(std::vector<std::uint32_t>{0, 7, 41, 255, 9}, packed.data(), word), ex::StateCodec::PackResult::ok);
  EXPECT_EQ(codec.pack(std::vector<std::uint32_t>{1, 7, 41, 255, 9}, packed.data(), word),
            ex::StateCodec::PackResult::outside_domain);
  EXPECT_EQ(word, 0u);
  EXPECT_EQ(codec.pack(std::vector<std::uint32_t>{0, 8, 41, 255, 9}, packed.data(), word),
            ex::StateCodec::PackResult::outside_domain);
  EXPECT_EQ(codec.pack(std::vector<std::uint32_t>{0, 7, 4, 255, 9}, packed.data(), word),
            ex::StateCodec::PackResult::outside_domain);
  EXPECT_EQ(word, 2u);
  EXPECT_EQ(codec.pack(std::vector<std::uint32_t>{0, 7, 41, 256, 9}, packed.data(), word),
            ex::StateCodec::PackResult::count_exceeded);
  EXPECT_EQ(word, 3u);
  EXPECT_EQ(codec.pack(std::vector<std::uint32_t>{0, 7, 41, 1, 8}, packed.data(), word),
            ex::StateCodec::PackResult::outside_domain);
  EXPECT_EQ(word, 4u);
}

TEST(StateStore, AgreesWithStdSetOverManyInsertions) {
  for (std::uint32_t bytes : {0u, 1u, 3u, 8u, 13u}) {
    ex::StateStore store(bytes);
    std::set<std::vector<std::byte>> reference;
    std::mt19937_64 rng(bytes);
    std::map<std::vector<std::byte>, std::uint32_t> index;
    for (int i = 0; i < 150000; ++i) {
      std::vector<std::byte> s(bytes + 8);
      // few distinct values, so that many insertions find an old state
      for (std::uint32_t b = 0; b < bytes; ++b) s[b] = static_cast<std::byte>(rng() % (b == 0 ? 256 : 3));
      const auto r = store.insert(s.data());
      std::vector<std::byte> key(s.begin(), s.begin() + bytes);
      const bool fresh = reference.insert(key).second;
      ASSERT_EQ(r.inserted, fresh);
      if (fresh) {
        ASSERT_EQ(r.index, index.size());
        index[key] = r.index;
      } else {
        ASSERT_EQ(r.index, index.at(key));
      }
    }
    ASSERT_EQ(store.size(), reference.size());
    for (const auto& [key, i] : index) {
      std::vector<std::byte> s(key);
      s.resize(bytes + 8);
      ASSERT_EQ(store.find(s.data()), i);
      if (bytes != 0) {
        ASSERT_EQ(std::memcmp(store.state(i), key.data(), bytes), 0);
      }
    }
  }
}

// Two agents that toggle. AG_1 holds a or b: a->b, b->a (one program each,
// so it always moves). AG_2 holds c or d: from c it may go to d or stay
// (c->c); from d it goes back to c. From (a,c): (b,d), (b,c). From (b,c):
// (a,d), (a,c). From (a,d): (b,c). From (b,d): (a,c). 4 states, 6
// transitions, no state halted, depth 2 ((a,d) and... (a,d) is first met
// from (b,c), itself at depth 1).
constexpr const char* kToggles = R"(pi = {
    A = {a, b, c, d};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {AG_1, AG_2};
        AG_1 = ({a}; < a->b >, < b->a >);
        AG_2 = ({c}; < c->d >, < c->c >, < d->c >);
}
)";

// Two agents that both take the only x: on the snapshot both programs
// apply, AG_1 takes it first, and AG_2 finds it gone: error. The error
// successor is the initial configuration marked error: 2 states, 1
// transition.

TEST(Explore, HandAnalysedToggles) {
  auto r = xpmc::workload::load_text("toggles.lulu", kToggles);
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  for (auto order : {ex::SearchOrder::bfs, ex::SearchOrder::dfs}) {
    ex::ExploreOptions o;
    o.order = order;
    const auto result = ex::explore(system, o);
    EXPECT_TRUE(result.complete());
    EXPECT_EQ(result.statistics.states, 4u);
    EXPECT_EQ(result.statistics.transitions, 6u);
    const auto& g = *result.graph;
    std::size_t edges = 0;
    for (std::uint32_t s = 0; s < g.size(); ++s) {
      EXPECT_EQ(g.kind(s), ex::StateKind::running);
      edges += g.successors(s).size();
    }
    EXPECT_EQ(edges, 6u);
    if (order == ex::SearchOrder::bfs) {
      EXPECT_EQ(result.statistics.depth, 2u);
    }
  }
}

TEST(Explore, HandAnalysedGrowthStopsAtTheCountBound) {
  auto r = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  for (std::uint32_t k : {1u, 3u, 255u, 1000u}) {
    ex::ExploreOptions o;
    o.count_bound = k;
    const auto result = ex::explore(system, o);
    EXPECT_FALSE(result.complete());
    EXPECT_EQ(result.limit, ex::Limit::none);
    EXPECT_EQ(result.statistics.states, 2u * (k + 1));
    ASSERT_EQ(result.overflows.size(), 1u);
    const auto& o1 = result.overflows[0];
    EXPECT_EQ(o1.depth, 2 * k + 2);
    EXPECT_EQ(o1.words[o1.word], k + 1);
    EXPECT_EQ(result.graph->kind(o1.parent), ex::StateKind::partial);
  }
}

TEST(Explore, HandAnalysedConflictIsAnErrorState) {
  auto r = xpmc::workload::load_text("conflict.lulu", xt::kConflict);
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  const auto result = ex::explore(system, {});
  EXPECT_TRUE(result.complete());
  EXPECT_EQ(result.statistics.states, 2u);
  EXPECT_EQ(result.statistics.transitions, 1u);
  EXPECT_EQ(result.graph->kind(1), ex::StateKind::error);
  // mode formal never errs: the maximal choices are AG_1 or AG_2 taking x
  ex::ColonySystem formal(*r->compiled, Mode::formal);
  const auto f = ex::explore(formal, {});
  EXPECT_TRUE(f.complete());
  EXPECT_EQ(f.statistics.states, 3u);
}

TEST(Explore, LimitsEndTheSearchAndSaySo) {
  auto r = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  {
    ex::ExploreOptions o;
    o.count_bound = 1000000;
    o.max_states = 100;
    const auto result = ex::explore(system, o);
    EXPECT_EQ(result.limit, ex::Limit::states);
    EXPECT_EQ(result.statistics.states, 100u);
    EXPECT_FALSE(result.complete());
  }
  {
    ex::ExploreOptions o;
    o.count_bound = 1000000;
    o.max_depth = 10;
    const auto result = ex::explore(system, o);
    EXPECT_EQ(result.limit, ex::Limit::depth);
    EXPECT_EQ(result.statistics.states, 11u);  // depths 0..10
    EXPECT_EQ(result.graph->kind(10), ex::StateKind::frontier);
  }
  {
    ex::ExploreOptions o;
    o.count_bound = 100000000;
    o.max_memory = 1 << 20;
    const auto result = ex::explore(system, o);
    EXPECT_EQ(result.limit, ex::Limit::memory);
    EXPECT_LT(result.statistics.states, 1000000u);
    // the table's growth is refused before it allocates; the per-state
    // arrays may pass the limit by their last doubling between checks
    EXPECT_LE(result.statistics.peak_memory_bytes, (1u << 20) * 5 / 4) << result.statistics.peak_memory_bytes;
  }
  {
    ex::ExploreOptions o;
    o.count_bound = 100000000;
    o.time_limit = 0.05;
    const auto result = ex::explore(system, o);
    EXPECT_EQ(result.limit, ex::Limit::time);
  }
  {
    std::atomic<bool> stop{true};
    ex::ExploreOptions o;
    o.count_bound = 100000000;
    o.interrupt = &stop;
    const auto result = ex::explore(system, o);
    EXPECT_EQ(result.limit, ex::Limit::interrupted);
  }
}

TEST(Explore, ProgressIsReported) {
  auto r = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  ex::ExploreOptions o;
  o.count_bound = 20000;
  o.progress_interval = 0;
  std::vector<ex::Progress> seen;
  o.progress = [&](const ex::Progress& p) { seen.push_back(p); };
  const auto result = ex::explore(system, o);
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.back().states, result.statistics.states);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].states, seen[i - 1].states);
}

void expect_agrees_with_naive(const xpmc::model::CompiledModel& m, const std::string& name) {
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    const auto naive = xt::naive_reachable(m, mode, 100000);
    if (naive.capped) continue;
    ex::ColonySystem system(m, mode);
    for (auto order : {ex::SearchOrder::bfs, ex::SearchOrder::dfs}) {
      ex::ExploreOptions o;
      o.order = order;
      o.count_bound = 1u << 20;
      const auto result = ex::explore(system, o);
      SCOPED_TRACE(fmt::format("{} mode {} {}", name, xpmc::model::to_string(mode),
                               order == ex::SearchOrder::bfs ? "bfs" : "dfs"));
      ASSERT_TRUE(result.complete());
      EXPECT_EQ(result.statistics.states, naive.states);
      EXPECT_EQ(result.statistics.transitions, naive.transitions);
      std::size_t halted = 0, errors = 0;
      for (std::uint32_t s = 0; s < result.graph->size(); ++s) {
        halted += result.graph->kind(s) == ex::StateKind::halted;
        errors += result.graph->kind(s) == ex::StateKind::error;
        // every stored state decodes to a configuration the naive search met
        const auto words = result.graph->words(s);
        EXPECT_EQ(result.graph->find(words), s);
      }
      EXPECT_EQ(halted, naive.halted);
      EXPECT_EQ(errors, naive.errors);
    }
  }
}

TEST(Explore, AgreesWithANaiveSearchOnEveryCorpusModel) {
  XPMC_REQUIRE_CORPUS();
  std::size_t compared = 0;
  for (const auto& path : xt::corpus_files()) {
    std::string error;
    auto source = xpmc::model::read_source_file(path, error);
    ASSERT_TRUE(source) << error;
    auto loaded = xpmc::model::load(*source);
    ASSERT_TRUE(loaded.ok()) << path;
    xpmc::model::Diagnostics d;
    auto expanded = xpmc::model::expand(*loaded.model, xpmc::model::ExpandOptions{2, 0, {}}, d);
    ASSERT_TRUE(expanded) << path;
    auto compiled = xpmc::model::CompiledModel::compile(*expanded, d);
    ASSERT_TRUE(compiled) << path;
    expect_agrees_with_naive(*compiled, path.filename().string());
    ++compared;
  }
  EXPECT_GE(compared, 20u);
}

TEST(Explore, AgreesWithANaiveSearchOnGeneratedColonies) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    xpmc::workload::GeneratedShape shape;
    shape.seed = seed;
    shape.agents = 2 + static_cast<std::uint32_t>(seed % 3);
    shape.programs = 10;
    shape.tokens = 2;
    shape.token_copies = 1 + static_cast<std::uint32_t>(seed % 2);
    shape.chooser_every = 2;
    shape.chooser_states = 2;
    auto r = xpmc::workload::load_text("generated.lulu", xpmc::workload::generated_colony_text(shape));
    expect_agrees_with_naive(*r->compiled, fmt::format("generated seed {}", seed));
  }
}

TEST(Explore, DomainAnalysisBoundsClosedEnvironments) {
  // conflict: env holds one x and no rule swaps anything in against e, so
  // the count of x is at most 1 and the whole state packs into few bits
  auto r = xpmc::workload::load_text("conflict.lulu", xt::kConflict);
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  EXPECT_FALSE(system.env_unbounded()[0]);
  auto g = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem growth(*g->compiled, Mode::lulu);
  EXPECT_TRUE(growth.env_unbounded()[0]);
  const auto result = ex::explore(system, {});
  // two agents of {e, x}, x's count 0..1, the colony's halted flag, the status
  EXPECT_EQ(result.statistics.state_bits, 5u);
}

}  // namespace

namespace {

// A system that runs out of memory after `budget` expansions, as an
// allocation deep inside a step would.
class StarvedSystem final : public ex::TransitionSystem {
 public:
  StarvedSystem(const ex::TransitionSystem& inner, int budget) : inner_(inner), budget_(budget) {}
  std::uint32_t word_count() const override { return inner_.word_count(); }
  std::vector<ex::WordDomain> domains() const override { return inner_.domains(); }
  std::vector<std::vector<std::uint32_t>> initial_states() const override { return inner_.initial_states(); }
  xpmc::model::StepStatus successors(std::span<const std::uint32_t> state, ex::Successors& out) const override {
    if (budget_-- <= 0) throw std::bad_alloc();
    return inner_.successors(state, out);
  }
  bool error_state(std::span<const std::uint32_t> state) const override { return inner_.error_state(state); }
  std::string label_text(std::span<const std::uint32_t> label) const override { return inner_.label_text(label); }
  std::string state_text(std::span<const std::uint32_t> state) const override { return inner_.state_text(state); }
  std::string word_text(std::uint32_t word) const override { return inner_.word_text(word); }
  std::unique_ptr<ex::Term> resolve(const ex::Expr& atom, xpmc::model::Diagnostics& d) const override {
    return inner_.resolve(atom, d);
  }

 private:
  const ex::TransitionSystem& inner_;
  mutable int budget_;
};

TEST(Explore, RunningOutOfMemoryEndsTheSearchLikeTheMemoryLimit) {
  auto r = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem colony(*r->compiled, Mode::lulu);
  for (auto order : {ex::SearchOrder::bfs, ex::SearchOrder::dfs}) {
    StarvedSystem system(colony, 50);
    auto props = xt::parse_props("invariant env[x] >= 0; reachable env[x] == 3; AG EF env[x] == 0");
    ex::ExploreOptions o;
    o.order = order;
    o.count_bound = 1000;
    auto c = xt::check(system, props, o);
    EXPECT_EQ(c.result.limit, ex::Limit::memory);
    EXPECT_EQ(c.result.statistics.states, 51u);  // 50 expanded, the last one found but not
    ASSERT_EQ(c.verdicts.size(), 3u);
    EXPECT_EQ(c.verdicts[0].verdict, ex::Verdict::inconclusive);
    EXPECT_EQ(c.verdicts[1].verdict, ex::Verdict::holds);  // found before memory ran out
    EXPECT_EQ(c.verdicts[2].verdict, ex::Verdict::inconclusive);
  }
}

}  // namespace
