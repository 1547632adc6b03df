#pragma once
// Lock files that hold the pid of the process holding them: a sweep's or a
// calibration's run file while it is written (study/jobs.cpp), a packing
// while it is made (lua/bind_packing.cpp). A lock whose process is gone, or
// is a zombie, is stale and taken over.
#include <string>

namespace demlab {

// The pid a lock file names, 0 when unreadable.
long lock_holder(const std::string& path);
// A process that exists and is not a zombie: a run killed with its sweep stays
// a zombie until its new parent reaps it, which in a container may be never.
bool process_alive(long pid);
// Takes the lock for this process (its pid written), unless a live other
// process holds it: then returns that process's pid (0: taken).
// SimulationError when the file cannot be made.
long take_lock(const std::string& path);

}  // namespace demlab
