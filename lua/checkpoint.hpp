#pragma once
// Checkpoint and restart of a protocol run (`demlab run --checkpoint-every`,
// `--restart`). A Lua call stack cannot be written to a file, so the
// protocol's position is kept as a journal instead:
//
//   - With checkpointing on, every Simulation method (and tostring(sim),
//     demlab.steps_taken) goes through a journaling wrapper that appends the
//     values the call returned to Lua, with a hash of its arguments. Those
//     are the only engine values a protocol ever sees; the rest of the demlab
//     module (params, material, record, meta, sample_radii, ...) is a
//     function of its arguments and the command line.
//   - A checkpoint, written at a step boundary inside sim:step / run_until
//     (or, after SIGINT/SIGTERM, at the entry of the next engine call), holds
//     the journal, the state of every live simulation (engine/io/checkpoint.hpp),
//     the run record, the step counters, the position inside the current call
//     (steps done) and what the run was (program, protocol hash, library hash,
//     material, --set, --seed).
//   - A restart runs the protocol again from its first line. Lua is
//     deterministic given the same values, so it makes the same calls:
//     engine calls are answered from the journal without running (their
//     arguments checked against the hashes: a protocol that takes another
//     path stops with a message instead of going on wrong), until the call
//     during which the checkpoint was written. There every simulation, the
//     run record and the counters are loaded, the call goes on from the
//     saved step, and the run continues live.
// Limits (README "Checkpoint and restart"): Lua callbacks given to engine
// calls (sim:select(function), run_until's predicate) are not re-run on
// restart, so they must not change variables outside themselves; a run
// that caught an engine error with pcall cannot be restarted; the thermal
// module's state is not stored.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"

struct lua_State;

namespace demlab::lua {

struct RunContext;

// What a run is: a restart must match it.
struct RunIdentity {
  std::string program_version, git_revision;
  std::string protocol;           // path as given
  uint64_t protocol_hash = 0;     // FNV-1a of the protocol text
  uint64_t library_hash = 0;      // of the protocol library (lua/demlab/*.lua)
  std::string material;           // --material as given
  uint64_t material_hash = 0;     // of the material file (0: embedded default)
  std::map<std::string, std::string> sets;
  uint64_t seed = 1;
  bool sandboxed = true;
  std::string vtk_dir;
  // carried over to a restart as defaults, not compared
  std::string out, checkpoint_every, checkpoint_path;
};

// Where the protocol stood when a checkpoint was written.
struct CallPosition {
  enum Kind : uint8_t { kEntry = 0, kStep = 1, kRunUntil = 2 };
  Kind kind = kEntry;
  int64_t done = 0;  // steps of the call already taken (kStep, kRunUntil)
};

class Checkpointing {
 public:
  // path: where checkpoints go; every_steps / every_seconds: the trigger
  // (0: none; then only SIGINT/SIGTERM writes one).
  Checkpointing(std::string path, int64_t every_steps, double every_seconds, RunIdentity id);

  // Reads a checkpoint for a restart; throws CheckpointError naming the file
  // and what is wrong (missing, truncated, damaged, another format).
  static Checkpointing read(const std::string& file);
  const RunIdentity& identity() const { return id_; }
  void set_identity(const RunIdentity& id) { id_ = id; }
  void set_trigger(std::string path, int64_t every_steps, double every_seconds);
  int64_t steps_at_checkpoint() const { return steps_saved_; }
  double elapsed_at_checkpoint() const { return elapsed_saved_; }

  // Installs the journaling wrappers (after open_demlab).
  static void install(lua_State* L);

  // true while a restart is still answering calls from the journal.
  bool replaying() const { return restart_pending_; }
  // after the protocol ended: a restart that never reached its checkpoint
  void check_finished() const;

  // Inside sim:step / run_until, at a step boundary: writes a checkpoint
  // when one is due (or forced) and this call is a journaled top-level one.
  // Returns true when one was written.
  bool at_step_boundary(lua_State* L, CallPosition pos, bool force);
  // Steps the current call must skip (a restart resuming inside it).
  int64_t take_resume(CallPosition::Kind kind);
  // In steps: the next step count at which a checkpoint is due (INT64_MAX: none).
  int64_t next_due_steps() const { return every_steps_ > 0 ? next_due_ : INT64_MAX; }

  const std::string& last_written() const { return last_written_; }
  int64_t last_written_step() const { return last_step_; }
  size_t last_size() const { return last_size_; }          // bytes on disk
  size_t last_raw_size() const { return last_raw_size_; }  // before deflate
  double last_seconds() const { return last_seconds_; }
  int written() const { return written_; }

  // used by the wrapper (lua/checkpoint.cpp)
  struct Active {
    int level = -1;
    uint32_t name = 0;
    uint64_t args = 0;
  };
  int journaled_call(lua_State* L);
  struct Strings;
  // the running journaled call is the one at this Lua stack level (the C function now running)
  bool is_top_call(lua_State* L) const;

 private:
  Checkpointing();
  void write(lua_State* L, const CallPosition& pos, uint32_t name, uint64_t args);
  void restore(lua_State* L);
  void append_error_entry();

  RunIdentity id_;
  std::string path_;
  int64_t every_steps_ = 0;
  double every_seconds_ = 0.0;
  int64_t next_due_ = INT64_MAX;
  std::chrono::steady_clock::time_point last_time_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();

  // the journal: entries of (name hash u32, args hash u64, status u8, n u32, values)
  std::vector<uint8_t> journal_;
  uint64_t entries_ = 0;
  std::shared_ptr<Strings> strings_;  // interned short strings of the journal
  Active active_;  // the journaled top-level call running now (level -1: none)

  // a restart: the journal is answered up to switch_at_, then restored
  bool restart_pending_ = false;
  size_t cursor_ = 0;         // read position in journal_
  uint64_t replayed_ = 0;     // entries handed out
  uint64_t switch_at_ = 0;    // entries_ at the checkpoint
  uint32_t switch_name_ = 0;
  uint64_t switch_args_ = 0;
  CallPosition switch_pos_;
  CallPosition resume_;
  bool resume_set_ = false;
  RunRecord record_saved_;
  size_t rows_saved_ = 0;
  int64_t steps_saved_ = 0;
  double elapsed_saved_ = 0.0;
  std::vector<std::pair<int, std::vector<uint8_t>>> sims_saved_;  // serial, state
  std::vector<int> sims_dim_;
  std::string file_;  // the file a restart read

  std::string last_written_;
  int64_t last_step_ = 0;
  size_t last_size_ = 0, last_raw_size_ = 0;
  double last_seconds_ = 0.0;
  int written_ = 0;
};

// "5000" (steps) or "30s" / "10m" / "1h" (wall time); throws InputError naming the value.
void parse_checkpoint_every(const std::string& text, int64_t& steps, double& seconds);
// FNV-1a over the protocol library's .lua files (name and content, in name order).
uint64_t library_hash(const std::string& dir);
uint64_t file_hash(const std::string& path);  // 0 when it cannot be read

}  // namespace demlab::lua
