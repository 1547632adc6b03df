// A corpus of malformed inputs, generated from valid ones and hand-written,
// for the parsers a person feeds: material files and study files. Every case is malformed by construction (a truncation, a field
// removed, a wrong type, a value out of range, an unknown field, garbage),
// so each must end in an InputError naming the file: no crash, no other
// exception, and no silent default (a case that parses is a failure). Run
// under the ASan/UBSan build in CI, this is the bounded fuzz run of the
// hardening issue; the counts are printed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/core/error.hpp"
#include "materials/material_file.hpp"
#include "study/study_file.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("demlab_malformed_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Runs `parse` on each case; counts and reports every case that did not end in a clean InputError naming the file.
struct Corpus {
  std::string kind;
  int cases = 0;
  std::vector<std::string> failures;

  void expect_refused(const std::string& label, const fs::path& file, const std::function<void()>& parse) {
    ++cases;
    try {
      parse();
      failures.push_back(label + ": accepted (a silent default)");
    } catch (const InputError& e) {
      if (std::string(e.what()).find(file.filename().string()) == std::string::npos)
        failures.push_back(label + ": the message does not name the file: " + e.what());
    } catch (const std::exception& e) {
      failures.push_back(label + ": " + typeid(e).name() + " instead of InputError: " + e.what());
    }
  }
  void report() {
    std::printf("%s: %d malformed inputs, %zu not refused cleanly\n", kind.c_str(), cases, failures.size());
    for (const auto& f : failures) ADD_FAILURE() << kind << ": " << f;
  }
};

// Every way to break one JSON value at a path: removed, or of another type
// (a string field gets no string but the empty one), and, for a positive
// quantity, zero or negative.
std::vector<std::pair<std::string, json>> breakages(const json& doc, const std::vector<std::string>& required_paths,
                                                    const std::vector<std::string>& positive_paths) {
  std::vector<std::pair<std::string, json>> out;
  auto at = [](json& d, const std::string& path) -> json& { return d[json::json_pointer(path)]; };
  for (const std::string& p : required_paths) {
    json d = doc;
    const auto slash = p.rfind('/');
    at(d, p.substr(0, slash) == "" ? "" : p.substr(0, slash)).erase(p.substr(slash + 1));
    out.emplace_back("remove " + p, d);
    const bool is_string = at(d = doc, p).is_string();
    for (const json& bad : {json(nullptr), is_string ? json("") : json("abc"), json::array({1, 2}), json::object({{"x", 1}}),
                            json(true)}) {
      json e = doc;
      at(e, p) = bad;
      out.emplace_back(p + " = " + bad.dump(), e);
    }
  }
  for (const std::string& p : positive_paths)
    for (double v : {-1.0, 0.0, -1e300}) {
      json e = doc;
      at(e, p) = v;
      out.emplace_back(p + " = " + std::to_string(v), e);
    }
  return out;
}

TEST(MalformedInput, MaterialFiles) {
  const fs::path dir = scratch();
  const json doc = json::parse(default_material_json());
  Corpus c{"material files"};
  int k = 0;
  auto check_text = [&](const std::string& label, const std::string& text) {
    const fs::path f = dir / ("material_" + std::to_string(k++) + ".json");
    write(f, text);
    c.expect_refused(label, f, [&] { read_material_file(f.string()); });
  };
  const std::string text = doc.dump(2);
  for (size_t cut = 0; cut + 2 < text.size(); cut += std::max<size_t>(1, text.size() / 60)) check_text("truncated at " + std::to_string(cut), text.substr(0, cut));
  const auto cases = breakages(doc,
                               {"/name", "/density", "/law", "/reference_radius", "/params", "/macro", "/macro/E",
                                "/macro/nu", "/macro/sigma_c", "/macro/sigma_t", "/source"},
                               {"/density", "/reference_radius", "/macro/E", "/macro/sigma_c", "/macro/sigma_t"});
  for (const auto& [label, d] : cases) check_text(label, d.dump());
  for (const char* p : {"", "/macro"}) {
    json d = doc;
    d[json::json_pointer(p)]["densty"] = 1;
    check_text(std::string("unknown field in '") + p + "'", d.dump());
  }
  for (const std::string& key : {"knc", "kt", "rn", "mu"})
    for (const json& bad : {json("abc"), json(-1.0), json(nullptr)}) {
      json d = doc;
      d["params"][key] = bad;
      check_text("params." + key + " = " + bad.dump(), d.dump());
    }
  for (double nu : {0.5, 0.7, -1.0, -3.0}) {
    json d = doc;
    d["macro"]["nu"] = nu;
    check_text("nu = " + std::to_string(nu), d.dump());
  }
  std::mt19937_64 rng(7);
  for (int g = 0; g < 20; ++g) {
    std::string junk(1 + rng() % 200, ' ');
    for (char& ch : junk) ch = static_cast<char>(rng() % 256);
    check_text("garbage " + std::to_string(g), junk);
  }
  for (const char* hand : {"", "null", "[]", "42", "\"granite\"", "{", "{}", "{\"name\": \"x\"}", "{\"name\": 1e999}"})
    check_text(std::string("hand-written: ") + hand, hand);
  c.report();
  EXPECT_GE(c.cases, 150);
}

TEST(MalformedInput, StudyFiles) {
  const fs::path dir = scratch();
  const std::string protocol = (dir / "p.lua").string();
  write(protocol, "-- protocol\n");
  const std::string good = "return { protocols = { compression = 'p.lua' }, vary = { kt_knc = {0.1, 1.0} },\n"
                           "  method = 'lhs', samples = 4, seed = 1 }\n";
  write(dir / "good_study.lua", good);
  ASSERT_NO_THROW(read_study_file((dir / "good_study.lua").string()));
  Corpus c{"study files"};
  int k = 0;
  auto check = [&](const std::string& label, const std::string& text) {
    const fs::path f = dir / ("study_" + std::to_string(k++) + ".lua");
    write(f, text);
    c.expect_refused(label, f, [&] { read_study_file(f.string()); });
  };
  for (size_t cut = 1; cut + 3 < good.size(); cut += 5) check("truncated at " + std::to_string(cut), good.substr(0, cut));
  const std::vector<std::pair<std::string, std::string>> swaps = {
      {"samples = 4", "samples = 0"},       {"samples = 4", "samples = -3"},     {"samples = 4", "samples = 2.5"},
      {"samples = 4", "samples = 'four'"},  {"method = 'lhs'", "method = 'grid'"}, {"method = 'lhs'", "method = 3"},
      {"{0.1, 1.0}", "{1.0, 0.1}"},         {"{0.1, 1.0}", "{0.1}"},             {"{0.1, 1.0}", "{-1, 1}"},
      {"{0.1, 1.0}", "{'a', 'b'}"},         {"kt_knc", "kt_kcn"},                {"'p.lua'", "'missing.lua'"},
      {"'p.lua'", "42"},                    {"seed = 1", "seed = -1"},           {"seed = 1", "seed = 'x'"},
      {"seed = 1", "seed = 1, colour = 'red'"}, {"return {", "return 42 --"},     {"return {", "error('boom') return {"},
      {"return {", "os.execute('true') return {"}, {"return {", "while true do end return {"},
      // error values that are no string, or a string without the position
      {"return {", "error({}) return {"}, {"return {", "error(nil) return {"}, {"return {", "error('boom', 0) return {"},
      // memory: refused by the budget, not by the machine
      {"return {", "local s = string.rep('x', 1 << 30) return {"},
      {"return {", "local t = {} for i = 1, 1e9 do t[i] = i end return {"},
      // a metamethod that would run (and fail) outside the protected call
      {"{0.1, 1.0}", "setmetatable({}, {__index = function() error('x') end})"},
      {"{0.1, 1.0}", "setmetatable({}, {__index = function() while true do end end})"},
      // a path the system cannot check (a name longer than NAME_MAX)
      {"'p.lua'", "string.rep('p', 300)"}};
  for (const auto& [from, to] : swaps) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    check("'" + from + "' -> '" + to + "'", t);
  }
  std::mt19937_64 rng(11);
  for (int g = 0; g < 10; ++g) {
    std::string junk(1 + rng() % 120, ' ');
    for (char& ch : junk) ch = static_cast<char>(rng() % 256);
    check("garbage " + std::to_string(g), junk);
  }
  c.report();
  EXPECT_GE(c.cases, 50);
}

}  // namespace
}  // namespace demlab
