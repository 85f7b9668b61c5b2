// The canonical printer: normalised Lulu that re-parses, without a single
// leniency warning, to a model equal to the one printed.
#pragma once

#include <string>

#include "xpmc/model/model.hpp"

namespace xpmc::model {

/// Prints `model` as Lulu: four-space indentation, one program per line,
/// commas everywhere Lulu's own examples put them, keys in the order
/// A, e, f, n, env, B, then the agents (and global_env, in_global_env,
/// out_global_env, C, then the colonies for a swarm). Keys the model does not
/// have are not printed, except `e` and `f`, which are printed with Lulu's
/// defaults when undeclared.
std::string print(const Model& model);

std::string print(const SimpleRule& rule);
std::string print(const Rule& rule);
std::string print(const Program& program);

}  // namespace xpmc::model
