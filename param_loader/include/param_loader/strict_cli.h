// Strict command-line parsing for the stack's C++ tools (issue 11: CLI hygiene). No ROS needed.
//
// Every value is parsed whole: "5x", "2abc", " 5", "" are refused (std::stod would take the 5);
// NaN and infinities are refused; a value outside its Range is refused, naming the flag and the
// value. An output that cannot be written is found before any work is done. A tool turns every
// such problem into one line on stderr and exit status 2, never a traceback or an abort:
//
//   Options parseArgs(int argc, char** argv) {          // throws cli::UsageError
//     cli::Args args(argc, argv);
//     while (args.next()) {
//       if (args.is("--duration-s")) o.duration_s = args.number(param_loader::Range::above(0));
//       else if (args.is("--seed")) o.seed = args.integer(0, INT64_MAX);
//       else if (args.is("--out")) o.out = args.output();   // checked writable now
//       else args.unknown();
//     }
//   }
//   int main(int argc, char** argv) {
//     try { o = parseArgs(argc, argv); }
//     catch (const cli::UsageError& e) { return cli::usageError("make_bag", e, kUsage); }
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

#include "param_loader/range.h"

namespace param_loader {
namespace cli {

/// A bad command line: printed as "PROG: what()" and exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole of `text` as a finite double (decimal or exponent notation); false otherwise.
inline bool parseDouble(const std::string& text, double* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

/// The whole of `text` as a base-10 integer; false otherwise (also on overflow).
inline bool parseInt(const std::string& text, long long* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

inline std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

/// The flag's value as a finite number in `r`; throws UsageError naming both.
inline double toNumber(const std::string& flag, const std::string& text,
                       const Range& r = Range::any()) {
  double v = 0;
  if (!parseDouble(text, &v)) throw UsageError(flag + " " + quoted(text) + ": not a finite number");
  if (!r.contains(v)) throw UsageError(flag + " " + quoted(text) + ": must be in " + r.str());
  return v;
}

/// The flag's value as an integer in [lo, hi]; throws UsageError naming both.
inline long long toInteger(const std::string& flag, const std::string& text,
                           long long lo = std::numeric_limits<long long>::min(),
                           long long hi = std::numeric_limits<long long>::max()) {
  long long v = 0;
  if (!parseInt(text, &v)) throw UsageError(flag + " " + quoted(text) + ": not an integer");
  if (v < lo || v > hi)
    throw UsageError(flag + " " + quoted(text) + ": must be in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return v;
}

/// "" if `path` can be created or written, else the reason. Leaves no file behind when it
/// did not exist before, and never truncates an existing one.
inline std::string cannotWrite(const std::string& path) {
  if (path.empty()) return "empty path";
  struct stat st {};
  const bool existed = ::stat(path.c_str(), &st) == 0;
  if (existed && S_ISDIR(st.st_mode)) return "is a directory";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  if (!existed) ::unlink(path.c_str());
  return "";
}

/// Walks argv as `--flag value` pairs (and bare flags such as --help).
class Args {
 public:
  Args(int argc, char** argv) : argc_(argc), argv_(argv) {}

  /// Advances to the next flag; false at the end.
  bool next() {
    if (i_ + 1 >= argc_) return false;
    flag_ = argv_[++i_];
    return true;
  }
  const std::string& flag() const { return flag_; }
  bool is(const char* name) const { return flag_ == name; }

  /// The current flag's value (the next argument); throws when there is none.
  std::string value() {
    if (i_ + 1 >= argc_) throw UsageError(flag_ + " needs a value");
    return argv_[++i_];
  }
  double number(const Range& r = Range::any()) {
    const std::string f = flag_;
    return toNumber(f, value(), r);
  }
  long long integer(long long lo = std::numeric_limits<long long>::min(),
                    long long hi = std::numeric_limits<long long>::max()) {
    const std::string f = flag_;
    return toInteger(f, value(), lo, hi);
  }
  std::string choice(std::initializer_list<const char*> choices) {
    const std::string f = flag_, v = value();
    std::string all;
    for (const char* c : choices) {
      if (v == c) return v;
      all += (all.empty() ? "" : ", ") + std::string(c);
    }
    throw UsageError(f + " " + quoted(v) + ": must be one of {" + all + "}");
  }
  /// A non-empty string value.
  std::string text() {
    const std::string f = flag_, v = value();
    if (v.empty()) throw UsageError(f + ": must not be empty");
    return v;
  }
  /// An output file path, checked writable now (before any work is done).
  std::string output() {
    const std::string f = flag_, v = value();
    const std::string why = cannotWrite(v);
    if (!why.empty()) throw UsageError("cannot write " + f + " " + quoted(v) + ": " + why);
    return v;
  }
  [[noreturn]] void unknown() const { throw UsageError("unknown argument " + quoted(flag_)); }

 private:
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string flag_;
};

/// Checks an output path later (e.g. one derived from another): throws UsageError.
inline void requireWritable(const std::string& what, const std::string& path) {
  const std::string why = cannotWrite(path);
  if (!why.empty()) throw UsageError("cannot write " + what + " " + quoted(path) + ": " + why);
}

/// A tool's answer to a UsageError: "PROG: message" and the usage on stderr, exit status 2.
inline int usageError(const char* prog, const std::exception& e, const char* usage = nullptr) {
  std::fprintf(stderr, "%s: %s\n%s", prog, e.what(), usage ? usage : "");
  return 2;
}

}  // namespace cli
}  // namespace param_loader
