#pragma once
// The command line of one demlab command: its usage text, its options and
// positional arguments, parsed by one routine for every command. The options
// several commands share (--help, --threads, --seed, --jobs, --set) are
// declared here once with their ranges, so they read and fail alike: a
// malformed or out-of-range value is an InputError naming the option (exit 2,
// cli/exit_codes.hpp) before the command does any work. Boost's own
// conversions are not enough for that: "--seed -1" into an unsigned wraps to
// 1.8e19 without a word.
//
// Every --help reads alike: "Usage: <usage line>", the description, then
// the sections, each a capitalised heading after a blank line ("Options:",
// then e.g. "Report kinds:" through section()), defaults as typed.
#include <boost/program_options.hpp>
#include <cstdint>
#include <deque>
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace demlab::cli {

class CommandLine {
 public:
  // command: "run"; usage: the first lines of --help (usage line without "Usage: ", blank line, what the command does).
  CommandLine(std::string command, const std::string& usage);

  // The command's own options, listed in --help in the order added (after --help).
  boost::program_options::options_description_easy_init add() { return visible_.add_options(); }
  // A positional argument; max -1 takes all the remaining ones.
  template <class T>
  void positional(const char* name, T* target, int max = 1) {
    auto* v = boost::program_options::value(target);
    if (max != 1) v->multitoken();
    hidden_.add_options()(name, v);
    positional_.add(name, max);
  }

  // The shared options. Each keeps the target's value as its default.
  void threads(int* target, int min, const char* help);          // min .. kMaxThreads
  void seed(uint64_t* target, const char* help);                 // 0 .. 2^53 (run files store it as a double)
  void jobs(int* target, const char* help);                      // 1 .. kMaxJobs; commands default to local_cores()
  void sets(std::map<std::string, std::string>* target, const char* help);  // name=value, repeatable

  // false when --help was asked (the help is then printed on stdout and the command exits 0).
  bool parse(int argc, char** argv);
  bool given(const std::string& option) const;  // typed on the command line, not a default
  void print_help(std::ostream& os) const;

  // More than this many threads or jobs is a typo, not a machine.
  static constexpr int kMaxThreads = 256;
  static constexpr int kMaxJobs = 256;

  // The default of every --jobs: the cores of this machine.
  static int local_cores();

 private:
  std::string command_, usage_;
  boost::program_options::options_description visible_, hidden_;
  boost::program_options::positional_options_description positional_;
  boost::program_options::variables_map vm_;
  std::deque<int64_t> seeds_;                        // what --seed was typed as, before its range check
  std::deque<std::vector<std::string>> set_lists_;   // what --set was typed as, before it is split
  std::vector<std::function<void()>> checks_;        // conversions and range checks, after parsing
};

// A further section of a --help after the options, in the one heading style: "\nHeading:\n".
void section(std::ostream& os, const std::string& heading);

// A folder the command will create (with its parents) and write into: its
// nearest existing ancestor must be a folder this process may write, so a
// typo in --out is refused before the work, not after it. "" is the current folder.
void check_writable_dir(const std::string& dir, const char* option);

// name=value pairs ("--set n=400") into a map; InputError for a pair without a name or '='.
std::map<std::string, std::string> split_sets(const std::vector<std::string>& pairs);

}  // namespace demlab::cli
