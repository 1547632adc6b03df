// demlab run PROTOCOL.lua: its options into a RunRequest, then one
// RunSession (cli/run_session.hpp) does the run and writes the run file.
#include <cstdio>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/run_session.hpp"

namespace demlab::cli {

int cmd_run(int argc, char** argv) {
  // A protocol's print() lines reach a log file (a batch job's output) as
  // they are printed, not when a 4 KiB buffer fills or the run ends.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  namespace po = boost::program_options;
  RunRequest r;
  CommandLine cl("run", "demlab run PROTOCOL.lua [options]\n\nRuns a lab protocol (Lua) and writes an HDF5 run file.");
  cl.add()("material,m", po::value(&r.material),
           "material file (or a name from materials/); default: the embedded default material");
  cl.sets(&r.sets, "protocol parameter name=value (repeatable); see the protocol's demlab.params");
  cl.add()("out,o", po::value(&r.out), "run file to write (default: <protocol name>.h5 in the current directory)")(
      "vtk", po::value(&r.vtk), "also write particle snapshots as VTK (.vtu + .pvd) into this directory");
  cl.seed(&r.seed, "random seed (specimen generation and anything else random)");
  cl.threads(&r.threads, 0, "engine threads; 0: $DEMLAB_THREADS, else every core (results are the same for any count)");
  cl.add()("unsafe-lua", po::bool_switch(&r.unsafe_lua),
           "lift the protocol sandbox: all Lua libraries (io, os, C modules) and file reads anywhere")(
      "checkpoint-every", po::value(&r.checkpoint_every),
      "write a checkpoint every N steps (5000) or wall seconds (30s, 10m, 1h); SIGINT/SIGTERM then write a final one")(
      "checkpoint", po::value(&r.checkpoint_file), "the checkpoint file (default: <run file>.ckpt)")(
      "keep-checkpoint", po::bool_switch(&r.keep_checkpoint),
      "keep the checkpoint after a run that ends well (it is removed then; a failed or interrupted run keeps it)")(
      "restart", po::value(&r.restart),
      "continue the run a checkpoint file holds (protocol, --set, --seed and --material come from it); "
      "the result is identical to the uninterrupted run");
  cl.positional("protocol", &r.protocol);
  if (!cl.parse(argc, argv)) return kExitOk;
  r.seed_given = cl.given("seed");
  r.material_given = cl.given("material");
  RunSession(std::move(r)).run();
  return kExitOk;
}

}  // namespace demlab::cli
