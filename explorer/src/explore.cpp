#include "xpmc/explorer/explore.hpp"

#include <algorithm>
#include <functional>
#include <new>
#include <stdexcept>

#include "xpmc/model/heap.hpp"

namespace xpmc::explorer {

std::string_view to_string(Limit limit) noexcept {
  switch (limit) {
    case Limit::none: return "none";
    case Limit::states: return "max-states";
    case Limit::depth: return "max-depth";
    case Limit::memory: return "max-memory";
    case Limit::time: return "time-limit";
    case Limit::interrupted: return "interrupted";
  }
  return "?";
}

std::uint32_t LabelTable::intern(std::span<const std::uint32_t> words, double probability) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull ^ std::hash<double>{}(probability);
  for (std::uint32_t w : words) h = (h ^ w) * 0x100000001b3ull;
  for (auto [it, end] = index_.equal_range(h); it != end; ++it) {
    const auto known = this->words(it->second);
    if (probabilities_[it->second] == probability && std::equal(known.begin(), known.end(), words.begin(), words.end())) {
      return it->second;
    }
  }
  const auto id = size();
  words_.insert(words_.end(), words.begin(), words.end());
  starts_.push_back(words_.size());
  probabilities_.push_back(probability);
  index_.emplace(h, id);
  return id;
}

std::size_t LabelTable::memory_bytes() const noexcept {
  return 4 * words_.capacity() + 8 * (starts_.capacity() + probabilities_.capacity()) +
         index_.size() * (sizeof(std::uint64_t) + sizeof(std::uint32_t) + 2 * sizeof(void*)) +
         index_.bucket_count() * sizeof(void*);
}

std::vector<std::uint32_t> ExploredGraph::words(std::uint32_t state) const {
  std::vector<std::uint32_t> out(codec_.word_count());
  unpack(state, out);
  return out;
}

std::uint32_t ExploredGraph::find(std::span<const std::uint32_t> words) const {
  std::vector<std::byte> packed(codec_.bytes() + 8);
  std::uint32_t word = 0;
  if (codec_.pack(words, packed.data(), word) != StateCodec::PackResult::ok) return StateStore::kNone;
  return store_.find(packed.data());
}

std::uint32_t ExploredGraph::depth(std::uint32_t s) const noexcept {
  if (!depths_.empty()) return depths_[s];
  const auto it = std::upper_bound(level_starts_.begin(), level_starts_.end(), s);
  return static_cast<std::uint32_t>(it - level_starts_.begin()) - 1;
}

std::span<const std::uint32_t> ExploredGraph::predecessors(std::uint32_t s) const {
  if (reverse_offsets_.empty()) {
    // Built aside and kept only whole: a bad_alloc on the way (the
    // --max-memory limit) leaves no half-built relation behind.
    const std::uint32_t n = size();
    std::vector<std::uint64_t> offsets(std::size_t{n} + 1, 0);
    for (std::uint32_t t : targets_) ++offsets[t + 1];
    for (std::uint32_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
    std::vector<std::uint32_t> sources(targets_.size());
    std::vector<std::uint64_t> next(offsets.begin(), offsets.end() - 1);
    for (std::uint32_t from = 0; from < n; ++from) {
      for (std::uint32_t to : successors(from)) sources[next[to]++] = from;
    }
    reverse_sources_ = std::move(sources);
    reverse_offsets_ = std::move(offsets);
  }
  return {reverse_sources_.data() + reverse_offsets_[s], reverse_sources_.data() + reverse_offsets_[s + 1]};
}

std::vector<std::uint32_t> ExploredGraph::path_to(std::uint32_t s) const {
  std::vector<std::uint32_t> path;
  for (std::uint32_t at = s; at != StateStore::kNone; at = parents_[at]) path.push_back(at);
  std::reverse(path.begin(), path.end());
  return path;
}

// The search itself: one object per run, so the loop's state is named
// rather than threaded through a long function.
class Explorer {
 public:
  Explorer(const TransitionSystem& system, const ExploreOptions& options)
      : system_(system),
        options_(options),
        graph_(std::make_unique<ExploredGraph>(make_codec(system, options))),
        words_(system.word_count()),
        packed_(graph_->codec().bytes() + 8) {
    labels_ = options.keep_edges && options.keep_labels;
    successors_.labels = labels_;
    graph_->keep_labels_ = labels_;
  }

  ExploreResult run();

 private:
  static StateCodec make_codec(const TransitionSystem& system, const ExploreOptions& options) {
    const auto domains = system.domains();
    if (domains.size() != system.word_count()) throw std::logic_error("domains() disagrees with word_count()");
    return StateCodec(domains, options.count_bound);
  }
  // What the limit is checked against: the process's heap when it is
  // counted (heap.hpp), else the search's own structures.
  std::size_t in_use() const { return model::heap::counting() ? model::heap::live() : memory(); }
  // What the limit must leave free for the work after the search.
  std::size_t after() const {
    if (!options_.after_search) return 0;
    return options_.after_search(graph_->size(), graph_->targets_.size() + dfs_edges_.size());
  }
  bool past_limit(std::size_t growth) const {
    const std::size_t used = in_use(), more = after();
    return used > options_.max_memory || growth + more > options_.max_memory - used;
  }
  std::size_t memory() const {
    const ExploredGraph& g = *graph_;
    return g.store_.memory_bytes() + g.kinds_.capacity() + 4 * (g.parents_.capacity() + g.depths_.capacity()) +
           8 * g.offsets_.capacity() + 4 * g.targets_.capacity() + 8 * dfs_edges_.capacity() +
           4 * (dfs_stack_.capacity() + g.level_starts_.capacity()) + 4 * g.edge_labels_.capacity() +
           (labels_ ? 4 * dfs_labels_.capacity() + g.labels_.memory_bytes() : 0);
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  // Adds a state found from `parent` at `depth`; false when it could not be
  // stored (then `limit_` or an overflow says why).
  bool add(std::span<const std::uint32_t> words, std::uint32_t parent, std::uint32_t depth, std::uint32_t& index);
  bool check_limits(std::uint32_t depth);
  void report_progress(std::uint32_t depth);

  const TransitionSystem& system_;
  const ExploreOptions& options_;
  bool labels_ = false;  // keep each edge's label
  Successors successors_;
  std::unique_ptr<ExploredGraph> graph_;
  std::vector<std::uint32_t> words_;
  std::vector<std::byte> packed_;
  ExploreResult result_;
  Limit limit_ = Limit::none;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double next_progress_ = 0;
  std::uint64_t transitions_ = 0;
  std::uint32_t max_depth_seen_ = 0;
  std::size_t peak_ = 0;
  std::vector<bool> overflowed_word_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> dfs_edges_;
  std::vector<std::uint32_t> dfs_labels_;  // parallel to dfs_edges_ with labels_
  std::vector<std::uint32_t> dfs_stack_;
};

bool Explorer::add(std::span<const std::uint32_t> words, std::uint32_t parent, std::uint32_t depth,
                   std::uint32_t& index) {
  std::uint32_t word = 0;
  const auto packed = graph_->codec().pack(words, packed_.data(), word);
  if (packed != StateCodec::PackResult::ok) {
    Overflow o{parent, {words.begin(), words.end()}, word, depth};
    if (packed == StateCodec::PackResult::outside_domain) {
      if (!result_.internal_error) result_.internal_error = std::move(o);
    } else if (!overflowed_word_[word]) {
      overflowed_word_[word] = true;
      result_.overflows.push_back(std::move(o));
    }
    return false;
  }
  ExploredGraph& g = *graph_;
  if (options_.max_states != 0 && g.size() >= options_.max_states) {
    // Full: only states already stored can still be found.
    index = g.store_.find(packed_.data());
    if (index != StateStore::kNone) return true;
    limit_ = Limit::states;
    return false;
  }
  // A table growth that would pass --max-memory ends the search before it
  // allocates (the limit is otherwise checked every 1 024 expansions).
  if (options_.max_memory != 0 && g.store_.growth_bytes() != 0 && past_limit(g.store_.growth_bytes())) {
    index = g.store_.find(packed_.data());
    if (index != StateStore::kNone) return true;
    limit_ = Limit::memory;
    return false;
  }
  if (g.size() >= StateStore::max_states()) {
    index = g.store_.find(packed_.data());
    if (index != StateStore::kNone) return true;
    limit_ = Limit::states;
    return false;
  }
  // Room first, so that once the store holds a state nothing can fail to
  // record it (out of memory ends the search with a consistent graph).
  auto room = [](auto& v) {
    if (v.size() == v.capacity()) v.reserve(std::max<std::size_t>(64, v.capacity() * 2));
  };
  room(g.kinds_);
  room(g.parents_);
  if (options_.order == SearchOrder::dfs) {
    room(g.depths_);
    room(dfs_stack_);
  }
  const auto ins = g.store_.insert(packed_.data());
  index = ins.index;
  if (ins.inserted) {
    // An error state is terminal by what it holds: it needs no expansion.
    g.kinds_.push_back(system_.error_state(words) ? StateKind::error : StateKind::frontier);
    g.parents_.push_back(parent);
    if (options_.order == SearchOrder::dfs) g.depths_.push_back(depth);
    max_depth_seen_ = std::max(max_depth_seen_, depth);
    if (options_.order == SearchOrder::dfs) dfs_stack_.push_back(index);
  }
  return true;
}

bool Explorer::check_limits(std::uint32_t depth) {
  if (options_.interrupt && options_.interrupt->load(std::memory_order_relaxed)) {
    limit_ = Limit::interrupted;
    return false;
  }
  peak_ = std::max(peak_, memory());
  if (options_.max_memory != 0 && (past_limit(0) || model::heap::reached())) {
    limit_ = Limit::memory;
    return false;
  }
  const double t = elapsed();
  if (options_.time_limit > 0 && t > options_.time_limit) {
    limit_ = Limit::time;
    return false;
  }
  if (options_.progress && t >= next_progress_) {
    next_progress_ = t + options_.progress_interval;
    report_progress(depth);
  }
  return true;
}

void Explorer::report_progress(std::uint32_t depth) {
  options_.progress(Progress{graph_->size(), transitions_, depth, elapsed(), in_use()});
}

ExploreResult Explorer::run() {
  ExploredGraph& g = *graph_;
  overflowed_word_.assign(system_.word_count(), false);
  const bool bfs = options_.order == SearchOrder::bfs;
  if (bfs) g.level_starts_.push_back(0);
  for (const auto& init : system_.initial_states()) {
    if (init.size() != system_.word_count()) throw std::logic_error("an initial state has the wrong size");
    std::uint32_t index = 0;
    if (!add(init, StateStore::kNone, 0, index)) {
      if (limit_ != Limit::none) break;
      continue;
    }
    if (std::find(g.initial_.begin(), g.initial_.end(), index) == g.initial_.end()) g.initial_.push_back(index);
  }
  if (options_.keep_edges && bfs) g.offsets_.push_back(0);

  std::uint64_t expansions = 0;
  std::uint32_t next = 0;        // BFS: the next state to expand, in index order
  std::uint32_t level_end = g.size();
  std::uint32_t depth = 0;
  bool stopped = limit_ != Limit::none;
  // Running out of memory ends the search like --max-memory: what was
  // found is kept and reported, the rest is inconclusive.
  try {
  while (!stopped) {
    std::uint32_t s;
    if (bfs) {
      if (next >= g.size()) break;
      if (next == level_end) {
        ++depth;
        g.level_starts_.push_back(next);
        level_end = g.size();
      }
      s = next++;
    } else {
      if (dfs_stack_.empty()) break;
      s = dfs_stack_.back();
      dfs_stack_.pop_back();
      depth = g.depths_[s];
    }
    if ((++expansions & 1023) == 0 && !check_limits(depth)) break;
    if (g.kinds_[s] == StateKind::error) {
      if (options_.keep_edges && bfs) g.offsets_.push_back(g.targets_.size());
      continue;
    }
    if (options_.max_depth != 0 && depth >= options_.max_depth) {
      // Left unexpanded: a frontier state. The search goes on elsewhere
      // (with BFS every state after it is as deep, so they stay frontier too).
      if (limit_ == Limit::none) limit_ = Limit::depth;
      if (options_.keep_edges && bfs) g.offsets_.push_back(g.targets_.size());
      continue;
    }
    g.unpack(s, words_);
    const auto status = system_.successors(words_, successors_);
    StateKind kind = StateKind::running;
    if (status == model::StepStatus::halted) kind = StateKind::halted;
    if (status == model::StepStatus::error) kind = StateKind::error;
    const std::size_t n = status == model::StepStatus::finished ? successors_.size() : 0;
    for (std::size_t i = 0; i < n; ++i) {
      ++transitions_;
      std::uint32_t t = 0;
      if (!add(successors_.state(i), s, depth + 1, t)) {
        kind = StateKind::partial;
        if (limit_ != Limit::none && limit_ != Limit::depth) {
          stopped = true;
          break;
        }
        continue;
      }
      if (options_.keep_edges) {
        if (bfs) {
          g.targets_.push_back(t);
        } else {
          dfs_edges_.emplace_back(s, t);
        }
        if (labels_) {
          const auto label = g.labels_.intern(successors_.label(i), successors_.probability(i));
          (bfs ? g.edge_labels_ : dfs_labels_).push_back(label);
        }
      }
    }
    g.kinds_[s] = kind;
    if (options_.keep_edges && bfs) g.offsets_.push_back(g.targets_.size());
  }

  } catch (const std::bad_alloc&) {
    limit_ = Limit::memory;
  }

  // Every state from `next` on was never expanded (BFS), and the DFS stack
  // holds those that were not; their kinds stay `frontier`.
  if (options_.keep_edges) {
    try {
      if (bfs) {
        if (labels_ && g.edge_labels_.size() != g.targets_.size()) {
          // out of memory between an edge and its label: no labels
          std::vector<std::uint32_t>().swap(g.edge_labels_);
          g.keep_labels_ = false;
        }
        g.offsets_.resize(std::size_t{g.size()} + 1, g.targets_.size());
      } else {
        if (labels_ && dfs_labels_.size() != dfs_edges_.size()) {
          labels_ = false;  // out of memory between an edge and its label: no labels
          g.keep_labels_ = false;
        }
        g.offsets_.assign(std::size_t{g.size()} + 1, 0);
        for (const auto& e : dfs_edges_) ++g.offsets_[e.first + 1];
        for (std::uint32_t i = 0; i < g.size(); ++i) g.offsets_[i + 1] += g.offsets_[i];
        g.targets_.resize(dfs_edges_.size());
        if (labels_) g.edge_labels_.resize(dfs_edges_.size());
        std::vector<std::uint64_t> at(g.offsets_.begin(), g.offsets_.end() - 1);
        for (std::size_t e = 0; e < dfs_edges_.size(); ++e) {
          const auto slot = at[dfs_edges_[e].first]++;
          g.targets_[slot] = dfs_edges_[e].second;
          if (labels_) g.edge_labels_[slot] = dfs_labels_[e];
        }
        std::vector<std::pair<std::uint32_t, std::uint32_t>>().swap(dfs_edges_);
        std::vector<std::uint32_t>().swap(dfs_labels_);
      }
    } catch (const std::bad_alloc&) {
      // no room for the transition relation: the properties that need it
      // are inconclusive
      std::vector<std::uint64_t>().swap(g.offsets_);
      std::vector<std::uint32_t>().swap(g.targets_);
      std::vector<std::uint32_t>().swap(g.edge_labels_);
      g.keep_labels_ = false;
      limit_ = Limit::memory;
    }
  }
  if (options_.progress) report_progress(depth);

  result_.limit = limit_;
  result_.order = options_.order;
  Statistics& st = result_.statistics;
  st.states = g.size();
  st.transitions = transitions_;
  st.depth = max_depth_seen_;
  st.seconds = elapsed();
  st.memory_bytes = memory();
  st.peak_memory_bytes = std::max(peak_, st.memory_bytes);
  st.state_bytes = g.codec().bytes();
  st.state_bits = g.codec().bits();
  st.state_words = g.codec().word_count();
  result_.graph = std::move(graph_);
  return std::move(result_);
}

ExploreResult explore(const TransitionSystem& system, const ExploreOptions& options) {
  Explorer explorer(system, options);
  return explorer.run();
}

}  // namespace xpmc::explorer
