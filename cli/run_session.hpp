#pragma once
// One `demlab run`: a lab protocol run in the embedded Lua state and its run
// file written. The stages, in the order they happen:
//
//   take_restart_identity  --restart: the run's identity from the checkpoint; what is typed again must match
//   check_inputs           everything that can be checked before any work (exit 2, nothing written)
//   set_up_context         what the protocol sees of the command line; the engine's threads
//   set_up_checkpoint      --checkpoint-every / --checkpoint / a restart
//   set_up_sandbox         the folders a sandboxed protocol may read
//   check_set_names        --set against the protocol's parameters (cli/protocol_check.hpp)
//   stamp_record           provenance and the run's settings in the record
//   run_protocol           the Lua run under the signal guard, its failure turned into the record's error
//   write                  the run file, complete or marked incomplete, the VTK series of its
//                          snapshots (--vtk), and the closing lines
//
// The file is written whatever happens once the protocol has started: status
// "complete" only when the script ran to its end, otherwise "incomplete" with
// the error message, so a failed run is never mistaken for a finished one.
// cli/cmd_run.cpp only parses the options into a RunRequest.
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "lua/run_context.hpp"

namespace demlab::lua {
class Checkpointing;
}

namespace demlab::cli {

// What `demlab run` was given, as typed.
struct RunRequest {
  std::string protocol;                     // "" with --restart: the checkpoint's
  std::string material;                     // file or name; "": the embedded default
  bool material_given = false;
  std::map<std::string, std::string> sets;  // --set name=value
  std::string out, vtk;                     // run file ("": <protocol name>.h5), VTK folder
  uint64_t seed = 1;
  bool seed_given = false;
  int threads = 0;                          // 0: automatic
  bool unsafe_lua = false;
  std::string checkpoint_every, checkpoint_file, restart;
  bool keep_checkpoint = false;             // a run that ends well removes the checkpoint it wrote, unless this
};

class RunSession {
 public:
  explicit RunSession(RunRequest request);
  ~RunSession();
  // Throws InputError before any work; after the run file is written,
  // RunFailed (the protocol failed) or Interrupted (SIGINT/SIGTERM).
  void run();

 private:
  void take_restart_identity();
  void check_inputs();
  void set_up_context();
  void set_up_checkpoint();
  void set_up_sandbox();
  void stamp_record();
  void run_protocol();
  void write();

  void refuse_restart(const std::string& why) const;  // [[noreturn]]: InputError naming the checkpoint
  std::string with_checkpoint(const std::string& msg) const;
  void fail(const std::string& why);  // the run failed: the record says so
  void remove_checkpoint() const;
  void write_vtk() const;  // --vtk: the record's snapshots, once the protocol has ended

  RunRequest r_;
  std::string stem_;  // the protocol's file name without .lua
  lua::RunContext ctx_;
  std::shared_ptr<lua::Checkpointing> ck_;
  int signal_ = 0;       // the signal that stopped the run, 0 if none
  bool failed_ = false;  // the protocol did not run to its end (or diverged)
  double seconds_ = 0.0;  // wall time of the protocol run
};

}  // namespace demlab::cli
