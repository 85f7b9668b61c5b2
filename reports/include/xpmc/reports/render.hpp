// Pictures through Graphviz's libraries: a Drawing (nodes, edges, clusters
// and their attributes, as the views build them) becomes a libcgraph graph
// in memory, is laid out by libgvc (`dot`, `neato` or `sfdp`) and rendered
// to SVG, PNG, PDF or DOT. No `dot` process is ever started.
//
// The layout and SVG/DOT rendering use the plugins linked into the library
// (Graphviz's core renderers and its dot and neato layouts), with Graphviz's
// own font metrics: the same picture on every machine, whatever else is
// installed. PNG and PDF go through the cairo plugin (pango), which measures
// text with the machine's fonts.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace xpmc::reports {

enum class Format : std::uint8_t { svg, png, pdf, dot };
std::string_view to_string(Format f) noexcept;
/// The format a file name asks for by its extension (.svg, .png, .pdf,
/// .dot or .gv), or nothing.
std::optional<Format> format_of_path(std::string_view path);

enum class Layout : std::uint8_t { dot, neato, sfdp };
std::string_view to_string(Layout l) noexcept;

using Attributes = std::map<std::string, std::string>;

struct DrawNode {
  std::string id;     // unique within the drawing
  std::string label;  // plain text; "\n" breaks lines
  Attributes attributes;
  std::optional<std::size_t> cluster;  // index into Drawing::clusters
};

struct DrawEdge {
  std::size_t from = 0, to = 0;  // indices into Drawing::nodes
  std::string label;
  Attributes attributes;
};

struct DrawCluster {
  std::string label;
  Attributes attributes;
};

struct Drawing {
  std::string title;  // shown above the picture
  bool directed = true;
  Layout layout = Layout::dot;
  Attributes graph, node_defaults, edge_defaults;
  std::vector<DrawCluster> clusters;
  std::vector<DrawNode> nodes;
  std::vector<DrawEdge> edges;

  std::size_t add_node(std::string id, std::string label, Attributes a = {});
  void add_edge(std::size_t from, std::size_t to, std::string label = {}, Attributes a = {});
};

/// Graphviz could not lay out or render (a missing plugin, a format it
/// does not have); the message says which.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The drawing laid out and rendered: the file's bytes.
std::string render(const Drawing& drawing, Format format);

/// What a limited rendering may take. Graphviz's layouts allocate through
/// malloc and cannot be interrupted, so a limited rendering runs in a child
/// process: its data segment limited (RLIMIT_DATA) to what `max_memory`
/// leaves beside the parent's counted heap (model/heap.hpp), killed at the
/// deadline or on the interrupt, its bytes passed back through memory.
struct RenderLimits {
  std::size_t max_memory = 0;  // bytes for the whole process; 0: none
  std::optional<std::chrono::steady_clock::time_point> deadline;
  const std::atomic<bool>* interrupt = nullptr;
  bool limited() const noexcept { return max_memory != 0 || deadline || interrupt; }
};

/// A limit ended a limited rendering; the message says which.
class RenderStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// render() within `limits` (in-process when none is set). Throws
/// RenderError as render() does, RenderStopped when a limit ended it.
std::string render(const Drawing& drawing, Format format, const RenderLimits& limits);

}  // namespace xpmc::reports
