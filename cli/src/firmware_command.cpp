// `xpmc export firmware`: the model that was checked is the model that
// runs. Verifies the robot's colony in its loop first (as `xpmc verify
// --robot` does, with the firmware's count bound added), refuses when a
// property does not hold unless --unverified, then writes the C99 tables,
// the runtime, the Kilobot glue and a Makefile, all stamped with the
// model's hash and the verdicts (docs/firmware.md).
#include <algorithm>
#include <ostream>
#include <sstream>
#include <string_view>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "controller_input.hpp"
#include "exit_codes.hpp"
#include "export_command.hpp"
#include "output_file.hpp"
#include "verify_command.hpp"
#include "version.hpp"
#include "xpmc/fsm_export/firmware.hpp"

namespace xpmc::cli {

namespace {

// The property every export checks: the runtime's counts are uint8_t, and
// each count stays at most 254 after a tick, so that the copy a message
// brings into in_global_env before the next step still fits (255 would be
// exact for the other environments; one bound serves them all).
constexpr const char* kCountProperty = "firmware_counts_fit: counts_fit(254)";

// What an export directory may hold before it is replaced: the files an
// export writes, and what the Makefile builds from them.
bool replaceable(std::string_view entry, const std::vector<fsm_export::FirmwareFile>& files) {
  if (entry == "kilolib/" || entry == "xpmc.hex") return true;
  if (entry.ends_with(".elf") && entry.find('/') == std::string_view::npos) return true;  // make, make size
  if (entry.ends_with(".o") && entry.find('/') == std::string_view::npos) return true;
  return std::any_of(files.begin(), files.end(), [&](const auto& f) { return f.name == entry; });
}

}  // namespace

int run_export_firmware(const ExportFirmwareOptions& options, std::ostream& out, std::ostream& err) {
  const model::InputLog inputs;
  if (options.property_files.empty() && !options.unverified) {
    err << "xpmc: error: export firmware verifies first: give the properties with --props FILE (or export "
           "unchecked with --unverified)\n";
    return kExitBadInput;
  }
  auto controller = read_controller(options.file, options.strict, options.expansion, err);
  if (!controller) return kExitBadInput;
  if (controller->is_fsm()) {
    err << fmt::format("xpmc: error: {} is an FSM; export firmware exports a robot's colony (.lulu)\n",
                       options.file);
    return kExitBadInput;
  }
  auto setup = read_one_robot_setup(options.profile, "", "", err);
  if (!setup) return kExitBadInput;
  auto loop = controller_loop(*controller, setup->profile, model::Mode::lulu, kilobot::Scenario{}, nullptr, err);
  if (!loop) return kExitBadInput;
  const RunnableModel& runnable = *controller->colony;
  const model::CompiledModel& m = *runnable.compiled;
  if (auto why = fsm_export::firmware_unsupported(m, loop.get())) {
    err << fmt::format("xpmc: error: {} cannot be exported as firmware: {}\n", options.file, *why);
    return kExitBadInput;
  }

  // Verify, as `xpmc verify --robot` would.
  fsm_export::FirmwareStamp stamp;
  stamp.xpmc_version = std::string("xpmc ") + kXpmcVersion;
  stamp.source = options.file;
  stamp.robots = runnable.expansion.robots;
  stamp.robot_id = runnable.expansion.own_id;
  stamp.model_hash = fsm_export::firmware_model_hash(runnable.expanded);
  if (runnable.uses_wildcards) {
    stamp.expansion = fmt::format("wildcards expanded {} over robots 0..{}, own id {}",
                                  model::to_string(runnable.expansion.flavour), runnable.expansion.robots - 1,
                                  runnable.expansion.own_id);
  }
  int verified = kExitHolds;
  nlohmann::json verification = nullptr;
  std::ostringstream verify_text;  // the verification as verify prints it
  if (!options.property_files.empty()) {
    VerifyOptions v;
    v.file = options.file;
    v.property_files = options.property_files;
    v.properties = {kCountProperty};
    v.robot = true;
    v.profile = options.profile;
    v.expansion = options.expansion;
    v.strict = options.strict;
    v.max_states = options.max_states;
    v.time_limit = options.time_limit;
    v.json = true;
    v.no_progress = !options.progress;
    v.progress_given = options.progress;
    std::ostringstream json;
    v.text_copy = &verify_text;
    verified = run_verify(v, json, err);
    if (verified == kExitBadInput || verified == kExitInternal) return verified;
    try {
      verification = nlohmann::json::parse(json.str());
    } catch (const nlohmann::json::exception& e) {
      err << fmt::format("xpmc: internal error: verify's JSON does not parse: {}\n", e.what());
      return kExitInternal;
    }
    // each verdict with the run it comes from: the robot with free inputs, or a scenario
    auto run_of = [&](const nlohmann::json& p) -> std::string {
      const auto& runs = verification.at("runs");
      const auto index = p.at("run").get<std::size_t>();
      if (index >= runs.size() || runs[index].at("robot").is_null()) return "the colony alone";
      const auto& scenario = runs[index].at("robot").at("scenario");
      return scenario.is_null() ? "robot, free inputs" : fmt::format("robot, scenario {}", scenario.get<std::string>());
    };
    for (const auto& p : verification.at("properties")) {
      const std::string name = p.at("name").get<std::string>();
      stamp.properties.push_back({name.empty() ? p.at("text").get<std::string>() : name,
                                  p.at("verdict").get<std::string>(), run_of(p)});
    }
  }
  stamp.verified = verified == kExitHolds && !options.property_files.empty();
  const fsm_export::FirmwareLayout layout = fsm_export::firmware_layout(m, loop.get());
  const std::size_t config_bytes = m.agents().size() + layout.cells.size() + m.colonies().size() + 1;
  // The xpmc-firmware document: what was verified, and what was written
  // (nothing when the export was refused; the verification then comes whole).
  auto document = [&](nlohmann::json written, bool exported) {
    nlohmann::json props = nlohmann::json::array();
    for (const auto& v : stamp.properties) props.push_back({{"name", v.name}, {"verdict", v.verdict}, {"run", v.run}});
    nlohmann::json doc = {
        {"format", "xpmc-firmware"},
        {"version", 1},
        {"file", options.file},
        {"mode", "lulu"},
        {"expansion",
         {{"robots", runnable.expansion.robots},
          {"id", runnable.expansion.own_id},
          {"wildcards", std::string(model::to_string(runnable.expansion.flavour))},
          {"used", runnable.uses_wildcards}}},
        {"profile", options.profile.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.profile)},
        {"verified", stamp.verified},
        {"result", verified == kExitHolds ? "holds" : verified == kExitViolated ? "violated" : "inconclusive"},
        {"exported", exported},
        {"model_hash", fmt::format("{:016x}", stamp.model_hash)},
        {"xpmc_version", kXpmcVersion},
        {"properties", std::move(props)},
        {"output", options.output},
        {"files", std::move(written)},
        {"tables",
         {{"objects", m.objects().size()},
          {"agents", m.agents().size()},
          {"rules", m.rules().size()},
          {"slots", layout.slots},
          {"cells", layout.cells.size()},
          {"receivable", layout.receivable.size()},
          {"sendable", layout.sendable.size()},
          {"answerable", loop->answerables().size()},
          {"configuration_bytes", config_bytes}}}};
    if (!exported) doc["verification"] = verification;
    return doc;
  };
  if (!stamp.verified && !options.unverified) {
    std::string failing;
    for (const auto& v : stamp.properties) {
      if (v.verdict != "holds") failing += fmt::format("\n  {}: {} ({})", v.name, v.verdict, v.run);
    }
    err << fmt::format("xpmc: error: {} not exported: not every property holds{}\n"
                       "  (--unverified exports anyway and stamps the files as unverified)\n",
                       options.file, failing);
    // what verify found, as verify shows it: the runs, the verdicts and the counterexamples
    if (options.json) {
      out << json_document(document(nlohmann::json::array(), false));
    } else {
      out << verify_text.str();
    }
    return verified;
  }

  // Write.
  std::vector<fsm_export::FirmwareFile> files = fsm_export::firmware_tables(m, loop.get(), stamp);
  for (const auto& f : fsm_export::firmware_runtime()) {
    files.push_back({f.name == "kilolib.h" ? "kilolib/kilolib.h" : f.name, f.text});
  }
  files.push_back({"Makefile", fsm_export::firmware_makefile(options.file)});
  std::vector<OutputFile> outputs;
  nlohmann::json written = nlohmann::json::array();
  for (const auto& f : files) {
    outputs.push_back({f.name, f.text});
    written.push_back({{"name", f.name}, {"bytes", f.text.size()}});
  }
  std::string warning;
  if (const std::string failed = write_directory(
          options.output, outputs, [&files](std::string_view entry) { return replaceable(entry, files); }, &warning);
      !failed.empty()) {
    err << fmt::format("xpmc: error: {}\n", failed);
    return kExitBadInput;
  }
  if (!warning.empty()) err << fmt::format("xpmc: warning: {}\n", warning);

  if (options.json) {
    out << json_document(document(std::move(written), true));
    return verified;
  }
  out << fmt::format("wrote {}: firmware of {} ({} objects, {} rules; a configuration is {} bytes)\n",
                     options.output, options.file, m.objects().size(), m.rules().size(), config_bytes);
  if (stamp.verified) {
    out << fmt::format("verified: all {} properties hold (model hash {:016x})\n", stamp.properties.size(),
                       stamp.model_hash);
  } else {
    out << fmt::format("UNVERIFIED: exported with --unverified; the files say so (model hash {:016x})\n",
                       stamp.model_hash);
  }
  out << fmt::format("build it with: make -C {} KILOLIB=/path/to/kilolib   (make -C {} size: the runtime and "
                     "tables alone)\n",
                     options.output, options.output);
  return verified;
}

}  // namespace xpmc::cli
