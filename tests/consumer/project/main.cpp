// Loads a Lulu colony from a string through the installed xpmc::model.
#include <cstddef>
#include <iostream>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/source.hpp"

int main() {
  const xpmc::model::SourceFile file("inline.lulu", R"(pi = {
    A = {l_p, l_m};
    e = e;
    f = f;
    n = 2;
    env = {f, f, f, l_p, l_m};
    B = {AG_1, AG_2};
        AG_1 = ({e, e}; < e->f, e<->l_p >, < l_p->e, f<->e >);
        AG_2 = ({e, e}; < e->f, e<->l_m >, < l_m->e, f<->e >);
}
)");
  const xpmc::model::LoadResult result = xpmc::model::load(file);
  if (!result.ok()) {
    std::cerr << xpmc::model::render(result.diagnostics, file);
    std::cout << "load failed\n";
    return 1;
  }
  std::size_t agents = 0;
  for (const auto& colony : result.model->colonies) agents += colony.agents.size();
  std::cout << "agents: " << agents << "\n";
  return agents == 2 ? 0 : 1;
}
