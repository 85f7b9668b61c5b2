// Every file of the Lulu corpus loads cleanly, to the model Lulu builds:
// kind, colonies, agents in order, capacity and program counts per agent
// (counted by hand from the files).
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "model_testing.hpp"

namespace {

using namespace xpmc::testing;

struct AgentFact {
  std::string name;
  std::size_t programs;
};

struct ColonyFact {
  std::string name;
  std::uint32_t capacity;
  std::vector<AgentFact> agents;  // in definition order
};

struct FileFact {
  ModelKind kind;
  std::vector<ColonyFact> colonies;
};

const std::map<std::string, FileFact>& facts() {
  static const std::map<std::string, FileFact> table{
      {"lulu_kilobot_c__test_disperse.lulu",
       {ModelKind::swarm,
        {{"pi_disperse", 3, {{"command", 10}, {"motion", 8}, {"led_rgb", 8}, {"msg_distance", 3}}}}}},
      // the fourth program of msg_distance is a stray line Lulu skips
      {"lulu_kilobot_c__test_disperse_with_next.lulu",
       {ModelKind::swarm,
        {{"pi_disperse", 3, {{"command", 11}, {"motion", 8}, {"led_rgb", 8}, {"msg_distance", 3}}}}}},
      {"lulu_kilobot_c__test_in_out_pcolony_signal.lulu",
       {ModelKind::swarm,
        {{"xp_sync", 3, {{"command", 14}, {"motion", 8}, {"led_rgb", 10}, {"heartbeat", 3}}}}}},
      {"lulu_kilobot_c__test_light.lulu",
       {ModelKind::swarm, {{"pi_disperse", 3, {{"command", 5}, {"led_rgb", 8}, {"light_sensor", 3}}}}}},
      {"lulu_kilobot_c__test_pcolony.lulu",
       {ModelKind::colony, {{"pi", 3, {{"command", 5}, {"motion", 4}, {"led_rgb", 4}}}}}},
      {"lulu_kilobot_c__test_pswarm.lulu",
       {ModelKind::colony, {{"pi", 3, {{"command", 5}, {"motion", 4}, {"led_rgb", 4}}}}}},
      {"lulu_kilobot_c__test_swarm_2_signal.lulu",
       {ModelKind::swarm,
        {{"xp_sync", 3, {{"command", 14}, {"motion", 8}, {"led_rgb", 10}, {"heartbeat", 3}}}}}},
      {"lulu_kilobot_c__test_timer_static_course.lulu",
       {ModelKind::swarm, {{"pi_static", 4, {{"command", 21}, {"motion", 8}, {"led_rgb", 8}, {"timer", 3}}}}}},
      {"lulu_pcol_sim__input_ag_decrement.lulu", {ModelKind::colony, {{"pi", 2, {{"AG_1", 5}}}}}},
      {"lulu_pcol_sim__input_ag_increment.lulu", {ModelKind::colony, {{"pi", 2, {{"AG_1", 2}}}}}},
      {"lulu_pcol_sim__input_ag_increment_with_comment.lulu", {ModelKind::swarm, {{"pi_plus", 2, {{"AG_1", 2}}}}}},
      {"lulu_pcol_sim__input_generic.lulu", {ModelKind::colony, {{"pi", 2, {{"AG_1", 2}, {"AG_2", 2}}}}}},
      {"lulu_pcol_sim__input_pswarm.lulu",
       {ModelKind::swarm, {{"pi_plus", 2, {{"AG_1", 2}}}, {"pi_minus", 2, {{"AG_1", 5}}}}}},
      {"lulu_pcol_sim__input_pswarm_with_global_env.lulu",
       {ModelKind::swarm, {{"pi_plus", 2, {{"AG_1", 2}}}, {"pi_minus", 2, {{"AG_1", 5}}}}}},
      {"lulu_pcol_sim__input_wait_signal.lulu",
       {ModelKind::swarm,
        {{"xp_minus_straight", 2, {{"AG_command", 6}, {"AG_motion", 4}}},
         {"xp_minus_left", 2, {{"AG_command", 7}, {"AG_motion", 4}, {"AG_heartbeat", 2}}}}}},
      {"lulu_pcol_sim_c__input_pswarm_in_global_env_xp_plus.lulu",
       {ModelKind::swarm, {{"xp_plus", 2, {{"AG_1", 2}}}}}},
      {"lulu_pcol_sim_c__input_pswarm_out_global_env_xp_plus.lulu",
       {ModelKind::swarm, {{"xp_plus", 2, {{"AG_1", 2}}}}}},
      {"lulu_pcol_sim_c__pcol_decrement.lulu", {ModelKind::colony, {{"pi", 2, {{"AG_1", 5}}}}}},
      {"lulu_pcol_sim_c__pcol_decrement_fail.lulu", {ModelKind::colony, {{"pi", 2, {{"AG_1", 5}}}}}},
      {"lulu_pcol_sim_c__pcol_increment.lulu", {ModelKind::colony, {{"pi", 2, {{"AG_1", 2}}}}}},
      {"lulu_pcol_sim_c__pswarm_in_decrement_fail.lulu", {ModelKind::swarm, {{"xp_minus", 2, {{"AG_1", 5}}}}}},
      {"lulu_pcol_sim_c__wild_pcol.lulu",
       {ModelKind::swarm, {{"pi", 2, {{"command", 1}, {"motion", 2}, {"xtest", 3}}}}}},
  };
  return table;
}

TEST(CorpusTest, EveryFileLoadsWithoutErrors) {
  XPMC_REQUIRE_CORPUS();
  for (const auto& path : corpus_files()) {
    SCOPED_TRACE(path.filename().string());
    const Loaded l = load_text(read_text(path));
    EXPECT_TRUE(l.result.ok()) << dump(l.result.diagnostics);
    EXPECT_EQ(l.result.diagnostics.error_count(), 0u) << dump(l.result.diagnostics);
  }
}

TEST(CorpusTest, EveryFileHasItsFacts) {
  XPMC_REQUIRE_CORPUS();
  std::size_t checked = 0;
  for (const auto& path : corpus_files()) {
    const std::string name = path.filename().string();
    SCOPED_TRACE(name);
    const auto it = facts().find(name);
    if (it == facts().end()) {
      ADD_FAILURE() << "no facts for corpus file " << name;
      continue;
    }
    ++checked;
    const FileFact& fact = it->second;
    const Loaded l = load_text(read_text(path));
    ASSERT_TRUE(l.result.model.has_value()) << dump(l.result.diagnostics);
    const Model& m = *l.result.model;
    EXPECT_EQ(m.kind, fact.kind);
    EXPECT_EQ(m.name.value, fact.kind == ModelKind::swarm ? "pswarm" : "pi");
    ASSERT_EQ(m.colonies.size(), fact.colonies.size());
    if (fact.kind == ModelKind::swarm) {
      ASSERT_TRUE(m.colony_names.has_value());
      ASSERT_EQ(m.colony_names->items.size(), fact.colonies.size());
    }
    for (std::size_t c = 0; c < fact.colonies.size(); ++c) {
      const ColonyFact& cf = fact.colonies[c];
      const Colony& colony = m.colonies[c];
      SCOPED_TRACE(cf.name);
      EXPECT_EQ(colony.name.value, cf.name);
      if (fact.kind == ModelKind::swarm) {
        EXPECT_EQ(m.colony_names->items[c].value, cf.name);
      }
      ASSERT_TRUE(colony.capacity.has_value());
      EXPECT_EQ(colony.capacity->value, cf.capacity);
      std::vector<std::string> names;
      std::vector<std::size_t> programs;
      for (const auto& a : cf.agents) {
        names.push_back(a.name);
        programs.push_back(a.programs);
      }
      EXPECT_EQ(agent_names(colony), names);
      EXPECT_EQ(program_counts(colony), programs);
      for (const auto& agent : colony.agents) {
        EXPECT_EQ(agent.objects.size(), cf.capacity) << agent.name.value;
        for (const auto& prog : agent.programs) EXPECT_EQ(prog.rules.size(), cf.capacity) << agent.name.value;
      }
    }
  }
  EXPECT_EQ(checked, facts().size());
}

// The C order of a swarm and the B order of a colony can differ from
// definition order; in the corpus they differ for test_disperse*.
TEST(CorpusTest, AgentListOrderOfDisperse) {
  XPMC_REQUIRE_CORPUS();
  const Loaded l = load_text(read_text(corpus_dir() / "lulu_kilobot_c__test_disperse.lulu"));
  ASSERT_TRUE(l.result.model);
  const Colony& c = l.result.model->colonies.at(0);
  ASSERT_TRUE(c.agent_names);
  EXPECT_EQ(values(c.agent_names->items), (std::vector<std::string>{"command", "motion", "msg_distance", "led_rgb"}));
}

TEST(CorpusTest, GlobalEnvironmentsOfSwarms) {
  XPMC_REQUIRE_CORPUS();
  using Counts = std::map<std::string, std::uint32_t>;
  {
    const Loaded l = load_text(read_text(corpus_dir() / "lulu_pcol_sim__input_pswarm_with_global_env.lulu"));
    ASSERT_TRUE(l.result.model && l.result.model->global_env);
    EXPECT_EQ(l.result.model->global_env->counts(), (Counts{{"f", 2}, {"c", 1}}));
    EXPECT_FALSE(l.result.model->in_global_env);
  }
  {
    const Loaded l = load_text(read_text(corpus_dir() / "lulu_pcol_sim_c__input_pswarm_in_global_env_xp_plus.lulu"));
    ASSERT_TRUE(l.result.model && l.result.model->in_global_env && l.result.model->out_global_env);
    EXPECT_EQ(l.result.model->in_global_env->counts(), (Counts{{"f", 1}, {"l_p", 1}}));
    EXPECT_EQ(l.result.model->out_global_env->size(), 0u);
  }
  {
    // the commented-out keys are absent
    const Loaded l = load_text(read_text(corpus_dir() / "lulu_kilobot_c__test_swarm_2_signal.lulu"));
    ASSERT_TRUE(l.result.model);
    EXPECT_FALSE(l.result.model->global_env);
    EXPECT_FALSE(l.result.model->in_global_env);
    EXPECT_FALSE(l.result.model->out_global_env);
  }
  {
    const Loaded l = load_text(read_text(corpus_dir() / "lulu_pcol_sim_c__wild_pcol.lulu"));
    ASSERT_TRUE(l.result.model && l.result.model->global_env);
    EXPECT_EQ(l.result.model->global_env->counts(), (Counts{{"S_%id", 1}, {"B_*", 1}}));
  }
}

TEST(CorpusTest, ReadSourceFile) {
  XPMC_REQUIRE_CORPUS();
  const auto path = corpus_files().front();
  std::string error;
  const auto file = xpmc::model::read_source_file(path, error);
  ASSERT_TRUE(file.has_value()) << error;
  EXPECT_EQ(file->name(), path.string());
  EXPECT_EQ(file->text(), read_text(path));
  EXPECT_FALSE(xpmc::model::read_source_file(corpus_dir(), error).has_value());
  EXPECT_NE(error.find("directory"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(xpmc::model::read_source_file(corpus_dir() / "no_such_file.lulu", error).has_value());
  EXPECT_FALSE(error.empty());
}

}  // namespace
