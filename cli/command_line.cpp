#include "cli/command_line.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <thread>

#include "engine/core/error.hpp"

namespace demlab::cli {

namespace po = boost::program_options;

CommandLine::CommandLine(std::string command, const std::string& usage)
    : command_(std::move(command)), usage_(usage), visible_("Options") {
  visible_.add_options()("help,h", "show this help");
}

void CommandLine::threads(int* target, int min, const char* help) {
  visible_.add_options()("threads", po::value(target)->default_value(*target), help);
  checks_.push_back([target, min] {
    if (*target < min || *target > kMaxThreads)
      input_error("--threads ", *target, ": expected ", min, " to ", kMaxThreads,
                  min == 0 ? " (0: automatic)" : "");
  });
}

void CommandLine::seed(uint64_t* target, const char* help) {
  int64_t& typed = seeds_.emplace_back(static_cast<int64_t>(*target));
  visible_.add_options()("seed", po::value(&typed)->default_value(typed), help);
  checks_.push_back([target, &typed] {
    constexpr int64_t kMax = int64_t{1} << 53;  // the largest integer a double holds exactly
    if (typed < 0 || typed > kMax) input_error("--seed ", typed, ": expected 0 to ", kMax);
    *target = static_cast<uint64_t>(typed);
  });
}

void CommandLine::jobs(int* target, const char* help) {
  visible_.add_options()("jobs,j", po::value(target)->default_value(*target), help);
  checks_.push_back([target] {
    if (*target < 1 || *target > kMaxJobs) input_error("--jobs ", *target, ": expected 1 to ", kMaxJobs);
  });
}

void CommandLine::sets(std::map<std::string, std::string>* target, const char* help) {
  std::vector<std::string>& typed = set_lists_.emplace_back();
  visible_.add_options()("set,s", po::value(&typed)->composing(), help);
  checks_.push_back([target, &typed] { *target = split_sets(typed); });
}

bool CommandLine::parse(int argc, char** argv) {
  po::options_description all;
  all.add(visible_).add(hidden_);
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(positional_).run(), vm_);
    po::notify(vm_);
  } catch (const po::error& e) {
    input_error(e.what(), " (see demlab ", command_, " --help)");
  }
  if (vm_.count("help")) {
    print_help(std::cout);
    return false;
  }
  for (const auto& check : checks_) check();
  return true;
}

bool CommandLine::given(const std::string& option) const {
  return vm_.count(option) && !vm_[option].defaulted();
}

void CommandLine::print_help(std::ostream& os) const { os << "Usage: " << usage_ << "\n\n" << visible_; }

int CommandLine::local_cores() { return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kMaxJobs); }

void section(std::ostream& os, const std::string& heading) { os << "\n" << heading << ":\n"; }

void check_writable_dir(const std::string& dir, const char* option) {
  namespace fs = std::filesystem;
  fs::path p = fs::absolute(dir.empty() ? "." : dir);
  std::error_code ec;
  while (!fs::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  if (!fs::is_directory(p, ec)) input_error(option, " ", dir, ": '", p.string(), "' is not a folder");
  if (::access(p.c_str(), W_OK | X_OK) != 0) input_error(option, " ", dir, ": the folder '", p.string(), "' is not writable");
}

std::map<std::string, std::string> split_sets(const std::vector<std::string>& pairs) {
  std::map<std::string, std::string> out;
  for (const std::string& s : pairs) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) input_error("--set '", s, "': expected name=value");
    out[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return out;
}

}  // namespace demlab::cli
