#include "xpmc/model/runnable.hpp"

#include <stdexcept>
#include <utility>

#include "xpmc/model/stop.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::model {

std::string LoadedRunnable::rendered() const {
  if (!runnable && !source_) return {};
  return render(read, source()) + render(later, source());
}

LoadedRunnable load_runnable(std::unique_ptr<SourceFile> source, const RunnableOptions& options) {
  LoadedRunnable out;
  const StopPoll between(options.load.stop);
  auto r = std::make_unique<Runnable>();
  r->source = std::move(source);
  LoadResult loaded = load(*r->source, options.load);
  out.read = std::move(loaded.diagnostics);
  auto fail = [&](LoadStep step) {
    out.failed = step;
    out.source_ = std::move(r->source);
    return std::move(out);
  };
  if (!loaded.model || out.read.has_errors()) return fail(LoadStep::read);
  r->parsed = std::move(*loaded.model);
  r->uses_wildcards = has_wildcards(r->parsed);
  between.now();
  if (r->uses_wildcards && options.require_robots && !options.robots_given) return fail(LoadStep::needs_robots);
  r->expansion = options.expansion;
  // without wildcards the model as read is the one that runs: moved, not copied
  auto expanded = r->uses_wildcards ? expand(r->parsed, r->expansion, out.later)
                                    : expand(std::move(r->parsed), r->expansion, out.later);
  if (!expanded) return fail(LoadStep::expand);
  r->expanded = std::move(*expanded);
  between.now();
  if (r->uses_wildcards) {
    // The expansion may break what validation checked on the source (a
    // wildcard in an agent's objects changes its size): check again.
    ValidateOptions again = options.load.validate;
    again.stop = options.load.stop;
    validate(r->expanded, out.later, again);
    if (out.later.has_errors()) return fail(LoadStep::revalidate);
  }
  between.now();
  auto compiled = CompiledModel::compile(r->expanded, out.later);
  if (!compiled) return fail(LoadStep::compile);
  r->compiled = std::make_unique<CompiledModel>(std::move(*compiled));
  out.runnable = std::move(r);
  return out;
}

std::unique_ptr<Runnable> runnable_from_text(std::string name, std::string text, const RunnableOptions& options) {
  auto loaded = load_runnable(std::make_unique<SourceFile>(name, std::move(text)), options);
  if (!loaded.ok()) throw std::runtime_error(name + ": does not load:\n" + loaded.rendered());
  return std::move(loaded.runnable);
}

}  // namespace xpmc::model
