#include "xpmc/model/printer.hpp"

#include <fmt/format.h>

namespace xpmc::model {

namespace {

std::string braces(const std::vector<Name>& names) {
  std::string out = "{";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i != 0) out += ", ";
    out += names[i].value;
  }
  out += "}";
  return out;
}

void print_colony(std::string& out, const Colony& colony, const std::string& indent) {
  const std::string in = indent + "    ";
  out += fmt::format("{}{} = {{\n", indent, colony.name.value);
  if (colony.alphabet) out += fmt::format("{}A = {};\n", in, braces(colony.alphabet->items));
  // Always explicit: an undeclared e or f is Lulu's default 'e' or 'f'.
  out += fmt::format("{}e = {};\n", in, colony.e());
  out += fmt::format("{}f = {};\n", in, colony.f());
  if (colony.capacity) out += fmt::format("{}n = {};\n", in, colony.capacity->value);
  if (colony.env) out += fmt::format("{}env = {};\n", in, braces(colony.env->items));
  if (colony.agent_names) out += fmt::format("{}B = {};\n", in, braces(colony.agent_names->items));
  for (const auto& agent : colony.agents) {
    out += fmt::format("\n{}{} = ({};", in, agent.name.value, braces(agent.objects.items));
    for (std::size_t i = 0; i < agent.programs.size(); ++i) {
      out += fmt::format("\n{}    {}{}", in, print(agent.programs[i]), i + 1 < agent.programs.size() ? "," : "");
    }
    out += ");\n";
  }
  out += fmt::format("{}}}", indent);
}

}  // namespace

std::string print(const SimpleRule& rule) {
  return fmt::format("{}{}{}", rule.lhs.value, info(rule.kind).op, rule.rhs.value);
}

std::string print(const Rule& rule) {
  if (!rule.alternative) return print(rule.first);
  return fmt::format("{} / {}", print(rule.first), print(*rule.alternative));
}

std::string print(const Program& program) {
  std::string out = "< ";
  for (std::size_t i = 0; i < program.rules.size(); ++i) {
    if (i != 0) out += ", ";
    out += print(program.rules[i]);
  }
  out += " >";
  return out;
}

std::string print(const Model& model) {
  std::string out;
  if (model.kind == ModelKind::colony) {
    for (const auto& colony : model.colonies) print_colony(out, colony, "");
    out += "\n";
    return out;
  }
  out += fmt::format("{} = {{\n", model.name.value);
  if (model.global_env) out += fmt::format("    global_env = {};\n", braces(model.global_env->items));
  if (model.in_global_env) out += fmt::format("    in_global_env = {};\n", braces(model.in_global_env->items));
  if (model.out_global_env) out += fmt::format("    out_global_env = {};\n", braces(model.out_global_env->items));
  if (model.colony_names) out += fmt::format("    C = {};\n", braces(model.colony_names->items));
  for (const auto& colony : model.colonies) {
    out += "\n";
    print_colony(out, colony, "    ");
    out += ";\n";
  }
  out += "}\n";
  return out;
}

}  // namespace xpmc::model
