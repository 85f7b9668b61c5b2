// Firmware export: the C99 tables of a compiled colony (or P swarm) for
// the project's firmware runtime (fsm_export/runtime/, docs/firmware.md),
// with the Kilobot loop's tables when a robot loop is given, and the stamp
// of what was verified. The runtime reads the tables from flash on AVR and
// keeps a configuration in static memory: each agent's content as its
// number among the contents the agent can have, and one uint8_t count per
// (environment, object) pair that can ever be non-zero.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/model.hpp"

namespace xpmc::fsm_export {

/// Where the runtime keeps what: its count cells against the compiled
/// model's environments and objects, and the loop's message tables.
struct FirmwareLayout {
  static constexpr std::uint32_t kNoCell = 0xff;
  struct Cell {
    model::EnvId env;
    model::ObjectId object;
  };
  std::uint32_t slots = 0;               // agents' objects, as in model words
  std::vector<Cell> cells;               // environments in order, objects in id order within each
  std::vector<std::uint32_t> env_first;  // per environment its first cell, and cells.size() at the end
  struct Travel {
    model::ObjectId object;
    std::uint32_t cell;
  };
  std::vector<Travel> receivable;  // objects messages bring into in_global_env
  std::vector<Travel> sendable;    // objects END sends from out_global_env
  std::uint32_t end_cell = kNoCell;

  /// The cell of `object` in `env`, or kNoCell.
  std::uint32_t cell(model::EnvId env, model::ObjectId object) const;
};

/// Why `model` (with `loop`, when given) cannot be exported, or nothing:
/// ids, counts and indices must fit the runtime's bytes (at most 255
/// objects, 254 agents and count cells, 255 programs per agent and slots,
/// capacity 16, 254 contents per agent, 6 checking rules that swap with a
/// counted object per program, 255 distinct lists of count changes); a
/// robot's colony must be a single one.
std::optional<std::string> firmware_unsupported(const model::CompiledModel& model,
                                                const kilobot::RobotLoop* loop = nullptr);

/// The layout; `loop` adds what messages bring (the loop's receivable
/// objects) and the message tables.
FirmwareLayout firmware_layout(const model::CompiledModel& model, const kilobot::RobotLoop* loop = nullptr);

/// The model's identity in the stamp: XXH3-64 of the canonical Lulu text
/// of the expanded model (model/printer.hpp).
std::uint64_t firmware_model_hash(const model::Model& expanded);

struct FirmwareVerdict {
  std::string name;      // the property's name, or its text when unnamed
  std::string verdict;   // holds, violated, inconclusive
  std::string run;       // where it was checked: "robot, free inputs", "robot, scenario F"
};

/// What the exported files say was checked.
struct FirmwareStamp {
  std::string xpmc_version;
  std::string source;     // the Lulu file, as given
  std::string expansion;  // how wildcards were expanded, or empty
  std::uint32_t robots = 1;
  std::uint32_t robot_id = 0;
  std::uint64_t model_hash = 0;
  bool verified = false;  // every property held; false: exported with --unverified
  std::vector<FirmwareVerdict> properties;
};

struct FirmwareFile {
  std::string name;
  std::string text;
};

/// xpmc_model.h and xpmc_model.c: sizes and object ids as macros, the
/// tables, the initial configuration and the stamp. Throws
/// std::invalid_argument when firmware_unsupported() says why.
std::vector<FirmwareFile> firmware_tables(const model::CompiledModel& model, const kilobot::RobotLoop* loop,
                                          const FirmwareStamp& stamp);

/// The runtime's own files, the same for every model: xpmc_runtime.h,
/// xpmc_runtime.c, the Kilobot glue xpmc_kilobot.c, and kilolib.h (the
/// kilolib declarations the glue uses, for building without kilolib).
const std::vector<FirmwareFile>& firmware_runtime();

/// The exported directory's Makefile (for avr-gcc): `make` builds the
/// robot's firmware against kilolib, `make tables` the runtime and tables
/// alone, `make size` prints what the runtime and the tables take on the
/// robot (flash and RAM of xpmc_size_probe.c, which calls every runtime
/// entry point, less those of an empty program: the figure the
/// documentation and the benchmarks quote). `source` is named in a comment.
std::string firmware_makefile(const std::string& source);

}  // namespace xpmc::fsm_export
