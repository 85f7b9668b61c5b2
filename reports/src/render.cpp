// A Drawing through libcgraph and libgvc (render.hpp).
#include "xpmc/reports/render.hpp"

#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>
#include <graphviz/gvplugin.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "xpmc/model/escape.hpp"
#include "xpmc/model/heap.hpp"

extern "C" {
extern gvplugin_library_t gvplugin_core_LTX_library;          // renderers: svg, dot, ...
extern gvplugin_library_t gvplugin_dot_layout_LTX_library;    // dot
extern gvplugin_library_t gvplugin_neato_layout_LTX_library;  // neato, sfdp, ...
extern gvplugin_library_t gvplugin_pango_LTX_library;         // cairo: png, pdf
}

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer, in the sanitizer builds of every program that renders:
// Graphviz 2.42's dot layout allocates virtual and auxiliary edges for
// clusters through libgvc's gmalloc and never frees some of them, and the
// cairo plugin's fonts (PNG, PDF) keep fontconfig's caches for the life of
// the process. Both are suppressed by library. The graph, its nodes and
// edges are allocated by libcgraph, whose leaks are still reported.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libgvc.so\n"
         "leak:libfontconfig.so\n";
}
extern "C" const char* __lsan_default_options() { return "print_suppressions=0"; }
#endif

namespace xpmc::reports {

std::string_view to_string(Format f) noexcept {
  switch (f) {
    case Format::svg: return "svg";
    case Format::png: return "png";
    case Format::pdf: return "pdf";
    case Format::dot: return "dot";
  }
  return "svg";
}

std::optional<Format> format_of_path(std::string_view path) {
  const auto dot = path.rfind('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::string_view ext = path.substr(dot + 1);
  if (ext == "svg") return Format::svg;
  if (ext == "png") return Format::png;
  if (ext == "pdf") return Format::pdf;
  if (ext == "dot" || ext == "gv") return Format::dot;
  return std::nullopt;
}

std::string_view to_string(Layout l) noexcept {
  switch (l) {
    case Layout::dot: return "dot";
    case Layout::neato: return "neato";
    case Layout::sfdp: return "sfdp";
  }
  return "dot";
}

std::size_t Drawing::add_node(std::string id, std::string label, Attributes a) {
  nodes.push_back({std::move(id), std::move(label), std::move(a), std::nullopt});
  return nodes.size() - 1;
}

void Drawing::add_edge(std::size_t from, std::size_t to, std::string label, Attributes a) {
  edges.push_back({from, to, std::move(label), std::move(a)});
}

namespace {

// Plugins linked in, demand loading off: no configuration file is read and
// nothing is loaded with dlopen. Cairo (PNG, PDF) only where it is asked for,
// since its text layout measures with the machine's fonts.
const lt_symlist_t kPlain[] = {
    {"gvplugin_core_LTX_library", &gvplugin_core_LTX_library},
    {"gvplugin_dot_layout_LTX_library", &gvplugin_dot_layout_LTX_library},
    {"gvplugin_neato_layout_LTX_library", &gvplugin_neato_layout_LTX_library},
    {nullptr, nullptr},
};
const lt_symlist_t kCairo[] = {
    {"gvplugin_core_LTX_library", &gvplugin_core_LTX_library},
    {"gvplugin_dot_layout_LTX_library", &gvplugin_dot_layout_LTX_library},
    {"gvplugin_neato_layout_LTX_library", &gvplugin_neato_layout_LTX_library},
    {"gvplugin_pango_LTX_library", &gvplugin_pango_LTX_library},
    {nullptr, nullptr},
};

struct GraphDeleter {
  void operator()(Agraph_t* g) const { agclose(g); }
};

// cgraph (2.42) takes `char*` for strings it only reads.
char* text(std::string& s) { return s.data(); }

// Graphviz reads backslash escapes in labels (\n, \l, \N, ...): the text is
// written so that only its line breaks are read as such, and nothing in it
// (a control character, invalid UTF-8) reaches the SVG, which XML forbids.
std::string label_text(std::string_view s) { return model::escape::dot_label(s); }

void set(void* object, std::string key, std::string value) {
  std::string empty;
  agsafeset(object, text(key), text(value), text(empty));
}

void set_all(void* object, const Attributes& attributes) {
  for (const auto& [k, v] : attributes) set(object, k, v);
}

// One context of each kind for the life of the process. Graphviz 2.42's
// pango plugin caches the last font name it measured as a pointer into the
// context's font table, so a second cairo context after the first one was
// freed reads freed memory; a context kept alive avoids that. Graphviz is
// not thread-safe either: one rendering at a time.
std::mutex g_render_mutex;
GVC_t* context(bool cairo) {
  static GVC_t* plain = nullptr;
  static GVC_t* with_cairo = nullptr;
  GVC_t*& c = cairo ? with_cairo : plain;
  if (!c) c = gvContextPlugins(cairo ? kCairo : kPlain, 0);
  return c;
}

}  // namespace

std::string render(const Drawing& drawing, Format format) {
  const bool cairo = format == Format::png || format == Format::pdf;
  const std::lock_guard<std::mutex> lock(g_render_mutex);
  GVC_t* gvc = context(cairo);
  if (!gvc) throw RenderError("Graphviz: no context");
  std::string name = "xpmc";
  std::unique_ptr<Agraph_t, GraphDeleter> g(agopen(text(name), drawing.directed ? Agdirected : Agundirected, nullptr));
  if (!g) throw RenderError("Graphviz: cannot open a graph");
  set_all(g.get(), drawing.graph);
  if (!drawing.title.empty()) {
    set(g.get(), "label", label_text(drawing.title));
    set(g.get(), "labelloc", "t");
  }
  for (const auto& [k, v] : drawing.node_defaults) {
    std::string key = k, value = v;
    agattr(g.get(), AGNODE, text(key), text(value));
  }
  for (const auto& [k, v] : drawing.edge_defaults) {
    std::string key = k, value = v;
    agattr(g.get(), AGEDGE, text(key), text(value));
  }
  std::vector<Agraph_t*> clusters;
  for (std::size_t i = 0; i < drawing.clusters.size(); ++i) {
    std::string sub = fmt::format("cluster_{}", i);
    Agraph_t* c = agsubg(g.get(), text(sub), 1);
    if (!drawing.clusters[i].label.empty()) set(c, "label", label_text(drawing.clusters[i].label));
    set_all(c, drawing.clusters[i].attributes);
    clusters.push_back(c);
  }
  std::vector<Agnode_t*> nodes;
  for (const auto& n : drawing.nodes) {
    std::string id = n.id;
    Agraph_t* owner = n.cluster && *n.cluster < clusters.size() ? clusters[*n.cluster] : g.get();
    Agnode_t* node = agnode(owner, text(id), 1);
    if (!node) throw RenderError(fmt::format("Graphviz: cannot add node '{}'", n.id));
    set(node, "label", label_text(n.label));
    set_all(node, n.attributes);
    nodes.push_back(node);
  }
  for (std::size_t i = 0; i < drawing.edges.size(); ++i) {
    const auto& e = drawing.edges[i];
    if (e.from >= nodes.size() || e.to >= nodes.size()) throw std::invalid_argument("render: an edge to no node");
    std::string id = fmt::format("e{}", i);  // named: parallel edges stay distinct
    Agedge_t* edge = agedge(g.get(), nodes[e.from], nodes[e.to], text(id), 1);
    if (!edge) throw RenderError("Graphviz: cannot add an edge");
    if (!e.label.empty()) set(edge, "label", label_text(e.label));
    set_all(edge, e.attributes);
  }
  const std::string engine(to_string(drawing.layout));
  if (gvLayout(gvc, g.get(), engine.c_str()) != 0) {
    throw RenderError(fmt::format("Graphviz: the {} layout failed", engine));
  }
  char* data = nullptr;
  unsigned int length = 0;
  const std::string renderer = format == Format::dot ? "dot" : std::string(to_string(format));
  const int rendered = gvRenderData(gvc, g.get(), renderer.c_str(), &data, &length);
  std::string out;
  if (rendered == 0 && data) out.assign(data, length);
  if (data) gvFreeRenderData(data);
  gvFreeLayout(gvc, g.get());
  if (rendered != 0) throw RenderError(fmt::format("Graphviz: cannot render {}", renderer));
  return out;
}

namespace {

// A file in memory (memfd), closed with its owner.
struct MemoryFile {
  int fd = -1;
  explicit MemoryFile(const char* name) : fd(memfd_create(name, MFD_CLOEXEC)) {}
  ~MemoryFile() {
    if (fd >= 0) close(fd);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  std::string read_all() const {
    std::string out;
    if (lseek(fd, 0, SEEK_SET) < 0) return out;
    char buffer[65536];
    for (;;) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      out.append(buffer, static_cast<std::size_t>(n));
    }
    return out;
  }
};

bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// The child's data segment now (VmData, bytes): its limit is set above it.
std::size_t data_segment_bytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmData:", 0) == 0) return std::stoull(line.substr(7)) * 1024;  // "VmData:   1234 kB"
  }
  return 0;
}

// The child's exit codes.
constexpr int kRendered = 0, kRenderError = 2, kHeapLimit = 3, kNoMemory = 4;

[[noreturn]] void render_child(const Drawing& drawing, Format format, std::size_t room, int out_fd, int err_fd) {
  dup2(err_fd, STDERR_FILENO);  // Graphviz's messages, shown by the parent
  int code = kRendered;
  try {
    if (room != 0) {
      const std::size_t now = data_segment_bytes();
      const rlimit data{now + room, now + room};
      setrlimit(RLIMIT_DATA, &data);
    }
    const std::string bytes = render(drawing, format);
    if (!write_all(out_fd, bytes)) code = kNoMemory;
  } catch (const RenderError& e) {
    write_all(out_fd, e.what());
    code = kRenderError;
  } catch (const model::heap::LimitReached&) {
    code = kHeapLimit;
  } catch (const std::bad_alloc&) {
    code = kNoMemory;
  } catch (...) {
    code = kNoMemory;
  }
  _exit(code);
}

}  // namespace

std::string render(const Drawing& drawing, Format format, const RenderLimits& limits) {
  if (!limits.limited()) return render(drawing, format);
  const auto expired = [&] { return limits.deadline && std::chrono::steady_clock::now() >= *limits.deadline; };
  if (expired()) throw RenderStopped("the time limit was reached before the layout");
  // What the limit leaves for Graphviz beside the counted heap.
  std::size_t room = 0;
  if (limits.max_memory != 0) {
    const std::size_t held = model::heap::live();
    if (held >= limits.max_memory) throw RenderStopped("the --max-memory limit leaves no memory for the layout");
    room = limits.max_memory - held;
  }
  const MemoryFile out("xpmc-render-out"), messages("xpmc-render-err");
  if (out.fd < 0 || messages.fd < 0) throw RenderError(fmt::format("cannot create a memory file: {}", std::strerror(errno)));
  std::fflush(nullptr);
  const pid_t child = fork();
  if (child < 0) throw RenderError(fmt::format("cannot start the layout's process: {}", std::strerror(errno)));
  if (child == 0) render_child(drawing, format, room, out.fd, messages.fd);
  int status = 0;
  const char* stopped = nullptr;
  for (auto pause = std::chrono::microseconds(200);;) {
    const pid_t done = waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) throw RenderError(fmt::format("lost the layout's process: {}", std::strerror(errno)));
    if (!stopped && expired()) stopped = "the time limit was reached during the layout";
    if (!stopped && limits.interrupt && limits.interrupt->load(std::memory_order_relaxed)) stopped = "interrupted during the layout";
    if (stopped) {
      kill(child, SIGKILL);
      while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
      }
      throw RenderStopped(stopped);
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(20000));
  }
  const std::string said = messages.read_all();
  if (WIFEXITED(status) && WEXITSTATUS(status) == kRendered) {
    if (!said.empty()) std::fputs(said.c_str(), stderr);
    return out.read_all();
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == kRenderError) throw RenderError(out.read_all());
  if (limits.max_memory != 0) {
    // Graphviz ends the process when malloc fails ("out of memory", exit
    // 1); the sanitizers abort. Either way the layout needed more than the
    // limit left it.
    throw RenderStopped(fmt::format("the --max-memory limit was reached during the layout ({} left for it)",
                                    room >= (std::size_t{1} << 20) ? fmt::format("{} MiB", room >> 20)
                                                                    : fmt::format("{} bytes", room)));
  }
  throw RenderError(WIFSIGNALED(status) ? fmt::format("Graphviz's layout ended on signal {}", WTERMSIG(status))
                                        : fmt::format("Graphviz's layout failed (exit {}): {}", WEXITSTATUS(status), said));
}

}  // namespace xpmc::reports
