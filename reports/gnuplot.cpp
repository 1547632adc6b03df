#include "reports/gnuplot.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Runs `gnuplot script` with the working directory `dir`; returns the exit
// status and what gnuplot printed (stdout and stderr together).
int run_in(const std::string& dir, const std::string& gnuplot, const std::string& script, std::string& output) {
  int pipefd[2];
  if (pipe(pipefd) != 0) throw ToolError("gnuplot: cannot create a pipe");
  const pid_t pid = fork();
  if (pid < 0) throw ToolError("gnuplot: cannot fork");
  if (pid == 0) {
    dup2(pipefd[1], 1);
    dup2(pipefd[1], 2);
    close(pipefd[0]);
    close(pipefd[1]);
    if (chdir(dir.c_str()) != 0) _exit(126);
    execl(gnuplot.c_str(), "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipefd[1]);
  char buf[4096];
  ssize_t got;
  while ((got = read(pipefd[0], buf, sizeof buf)) > 0) output.append(buf, static_cast<std::size_t>(got));
  close(pipefd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

}  // namespace

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";  // a single quote inside '...'
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::string find_on_path(const std::string& program) {
  if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    const std::string candidate = (d.empty() ? std::string(".") : d) + "/" + program;  // empty entry: the current folder
    struct stat st;
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

std::string find_gnuplot() {
  const std::string g = find_on_path("gnuplot");
  if (g.empty())
    throw ToolError(
        "gnuplot not found on PATH, expected a gnuplot with the pngcairo terminal "
        "(Debian/Ubuntu: apt-get install gnuplot-nox; demlab.sh installs it)");
  return g;
}

void draw(const Figure& fig, const std::string& dir, const std::string& gnuplot) {
  // Data: one block per series, blocks separated by two blank lines (gnuplot's `index`).
  std::ostringstream dat, plot;
  int block = 0;
  for (const PlotSeries& s : fig.series) {
    if (s.x.size() != s.y.size())
      input_error("figure '", fig.name, "': series '", s.title, "' has ", s.x.size(), " x but ", s.y.size(), " y values");
    for (const auto& col : s.more)
      if (col.size() != s.x.size())
        input_error("figure '", fig.name, "': series '", s.title, "' has a column of ", col.size(), " values for ",
                    s.x.size(), " points");
    bool finite = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) finite = finite || (std::isfinite(s.x[i]) && std::isfinite(s.y[i]));
    if (!finite) continue;
    dat << "# " << s.title << "\n";
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      dat << number(s.x[i]) << ' ' << number(s.y[i]);
      for (const auto& col : s.more) dat << ' ' << number(col[i]);
      dat << '\n';
    }
    dat << "\n\n";
    std::string columns = "1:2";
    for (std::size_t c = 0; c < s.more.size(); ++c) columns += ":" + std::to_string(c + 3);
    plot << (block ? ", \\\n     " : "plot ") << gnuplot_quote(fig.name + ".dat") << " index " << block
         << " using " << columns << (s.y2 ? " axes x1y2" : "") << " with " << s.style << " title " << gnuplot_quote(s.title)
         << " noenhanced";
    ++block;
  }
  if (block == 0) input_error("figure '", fig.name, "': no series with a finite point to draw");

  std::ostringstream gp;
  gp << "# " << fig.name << ".gp — written by demlab report; rerun with: gnuplot " << fig.name << ".gp\n"
     << "set terminal pngcairo size " << fig.width << "," << fig.height << " enhanced font 'Sans,11' linewidth 1.2\n"
     << "set output " << gnuplot_quote(fig.name + ".png") << "\n"
     << "set encoding utf8\n"
     << "set title " << gnuplot_quote(fig.title) << "\n"
     << "set xlabel " << gnuplot_quote(fig.xlabel) << "\n"
     << "set ylabel " << gnuplot_quote(fig.ylabel) << "\n"
     << "set grid lc rgb '#dddddd'\n"
     << "set key " << fig.key << " box opaque\n"
     << "set datafile missing 'NaN'\n";
  if (!fig.y2label.empty()) gp << "set y2label " << gnuplot_quote(fig.y2label) << "\nset y2tics\nset ytics nomirror\n";
  if (fig.logx) gp << "set logscale x\n";
  if (fig.logy) gp << "set logscale y\n";
  for (const std::string& e : fig.extra) gp << e << "\n";
  gp << plot.str() << "\n";

  const std::filesystem::path base = std::filesystem::path(dir) / fig.name;
  for (const auto& [ext, text] : {std::pair<const char*, std::string>{".dat", dat.str()}, {".gp", gp.str()}}) {
    std::ofstream out(base.string() + ext);
    out << text;
    if (!out) throw ToolError("cannot write '" + base.string() + ext + "'");
  }
  std::filesystem::remove(base.string() + ".png");
  std::string output;
  const int rc = run_in(dir, gnuplot, fig.name + ".gp", output);
  if (rc != 0 || !std::filesystem::exists(base.string() + ".png"))
    throw ToolError("gnuplot failed on '" + base.string() + ".gp' (exit " + std::to_string(rc) + "): " + output);
}

PngInfo read_png_header(const std::string& path) {
  PngInfo info;
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return info;
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i)
    if (h[i] != sig[i]) return info;
  if (h[12] != 'I' || h[13] != 'H' || h[14] != 'D' || h[15] != 'R') return info;
  auto be32 = [&](int o) {
    return (std::uint32_t(h[o]) << 24) | (std::uint32_t(h[o + 1]) << 16) | (std::uint32_t(h[o + 2]) << 8) | h[o + 3];
  };
  info.width = be32(16);
  info.height = be32(20);
  info.valid = info.width > 0 && info.height > 0;
  return info;
}

Unit stress_unit(double magnitude) {
  magnitude = std::abs(magnitude);
  if (magnitude >= 1e9) return {1e9, "GPa"};
  if (magnitude >= 1e6) return {1e6, "MPa"};
  if (magnitude >= 1e3) return {1e3, "kPa"};
  return {1.0, "Pa"};
}

Unit force_unit(double magnitude) {
  magnitude = std::abs(magnitude);
  if (magnitude >= 1e6) return {1e6, "MN"};
  if (magnitude >= 1e3) return {1e3, "kN"};
  return {1.0, "N"};
}

}  // namespace demlab
