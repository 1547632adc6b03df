#pragma once
// What a protocol run shares with the Lua state: the run record being filled
// (series rows, attributes, snapshots), the command-line settings, and the
// progress sink. The driver (cli/cmd_run.cpp) owns it and writes the record
// to HDF5 at the end, complete or not, so a protocol error still leaves a
// file that says what happened and is marked incomplete.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"

namespace demlab::lua {

struct SimHandle;
class Checkpointing;

struct RunContext {
  RunRecord record;
  std::map<std::string, std::string> sets;  // --set key=value, as typed
  std::vector<std::string> declared;        // parameter names declared by demlab.params()
  uint64_t seed = 1;                        // --seed
  std::string material;                     // --material FILE or name; "" = the embedded default
  std::string vtk_dir;                      // --vtk DIR; "" = no VTK output (the driver writes the
                                            // record's snapshots there when the protocol ends)
  std::string protocol_path;
  // The sandbox (lua/sandbox.hpp): on for `demlab run` unless --unsafe-lua.
  // readable_dirs: where demlab's file-reading functions may read (empty: anywhere).
  bool sandboxed = false;
  std::vector<std::string> readable_dirs;
  int64_t steps = 0;                        // steps taken by all simulations of the run
  // The first SimulationError of a sim:step / sim:run_until (a divergence:
  // "step S: particle P ... non-finite ..."); "" if none. Kept even when the
  // protocol catches the Lua error, so such a run is never marked complete.
  std::string divergence;
  // Called by demlab.progress(fraction, label); fraction in [0, 1] or < 0 if unknown.
  std::function<void(double fraction, const std::string& label)> progress;
  // Called before the protocol prints (Lua's print): clears the progress line.
  std::function<void()> before_output;

  // Appends one row; columns absent from the row get NaN, new columns are
  // back-filled with NaN, so all series keep one length.
  void add_row(const std::vector<std::pair<std::string, double>>& row);
  size_t rows() const { return rows_; }
  void set_rows(size_t n) { rows_ = n; }  // a restart, with the record it restores

  // Every simulation the protocol made, by creation order (nullptr once
  // collected): what a checkpoint saves and a restart loads.
  std::vector<SimHandle*> sims;
  // Checkpoint and restart (lua/checkpoint.hpp); null when off.
  std::shared_ptr<Checkpointing> checkpoint;
  // The last checkpoint written in this run, "" if none (for messages such as
  // a divergence: the state to go back to).
  std::string last_checkpoint() const;

 private:
  size_t rows_ = 0;
};

}  // namespace demlab::lua
