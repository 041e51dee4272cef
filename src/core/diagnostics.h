// Warnings and errors with file:line:col, collected during loading and rendering.
// A bad line never aborts a load (DESIGN.md §3); the app prints a summary and --strict turns any
// warning into a failing exit status.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace illum {

enum class Severity { Note, Warning, Error };

// Text read from a file, quoted in a message (reliability issue #11, defect 5): at most
// `maxChars` characters, then "...", with control characters (C0, DEL and C1) and bytes that
// are not UTF-8 written as \xNN, so that a warning never carries a file's content wholesale,
// nor raw binary or terminal escapes to the terminal. Parsers quote only files that parsed as
// what they were read as (an MTL file with no `newmtl` or an OBJ with no OBJ statement gets one
// warning that quotes nothing).
inline constexpr size_t kMaxQuotedChars = 60;
std::string excerpt(std::string_view text, size_t maxChars = kMaxQuotedChars);
// The same escapes without the cap: a name shown whole (illum info's report, an error).
std::string printable(std::string_view text);
// A file name read from a file (mtllib, call, a map, a spectral file), quoted in a warning:
// whole up to kMaxQuotedPathChars (paths are longer than other quotes, and the whole path is
// what a user needs), then cut as excerpt() cuts, so that a name of megabytes does not become
// a warning line of megabytes (hostile-input hunt, m4).
inline constexpr size_t kMaxQuotedPathChars = 1024;
inline std::string quotedPath(std::string_view text) { return excerpt(text, kMaxQuotedPathChars); }

struct Diagnostic {
  Severity severity = Severity::Warning;
  std::string file;  // empty when not tied to a file
  int line = 0;      // 1-based, 0 = none
  int column = 0;    // 1-based, 0 = none
  std::string message;
  std::string category;  // groups repeated warnings for summaries, e.g. "unknown-keyword:foo"
};

// A file of millions of bad lines has millions of warnings: each category keeps its first
// kKeptPerCategory (in the order they were added, which the parsers make the same for any
// thread count) and only counts the rest, which print() and the reports fold into one line.
// (2 million bad `vt` lines took 5.6 GB and 257 s in `illum info`.)
inline constexpr size_t kKeptPerCategory = 1000;
// At most this many categories are counted by name; further ones count under "".
inline constexpr size_t kFoldedCategories = 1000;
// And at most this many are kept in all: some categories name what a file wrote (an unknown
// keyword's), so a file can make as many categories as it has lines.
inline constexpr size_t kKeptTotal = 20000;

class Diagnostics {
 public:
  Diagnostics() = default;
  Diagnostics(const Diagnostics& other) { *this = other; }
  Diagnostics& operator=(const Diagnostics& other) {
    if (this != &other) {
      std::scoped_lock lock(mutex_, other.mutex_);
      items_ = other.items_;
      kept_ = other.kept_;
      folded_ = other.folded_;
    }
    return *this;
  }

  void warn(std::string_view file, int line, int column, std::string message,
            std::string_view category = {});
  void warn(std::string message, std::string_view category = {}) {
    warn({}, 0, 0, std::move(message), category);
  }
  // The file, message and category are stored printable(): whatever a message quotes, no
  // diagnostic carries control characters or bytes that are not UTF-8.
  void add(Diagnostic d);

  // Counts `count` warnings of `category` that were folded before they reached here (a
  // parser's own cap): later ones of the category are folded too.
  void addFolded(const std::string& category, size_t count);
  // Adds everything `other` holds: its diagnostics in order, then what it folded.
  void addAll(const Diagnostics& other);

  // The diagnostics kept (each category's first kKeptPerCategory).
  std::vector<Diagnostic> all() const;
  // How many of each category were folded (counted, not kept).
  std::map<std::string, size_t> folded() const;
  size_t warningCount() const;  // folded ones included
  bool empty() const;

  // Prints every diagnostic as "file:line:col: warning: message"; for any category seen more
  // than `perCategory` times the rest are folded into one "... and N more" line.
  void print(std::ostream& out, size_t perCategory = 5) const;

  static std::string format(const Diagnostic& d);

 private:
  struct Folded {
    size_t count = 0, warnings = 0;  // diagnostics, and those of them that are warnings
  };
  // (Callers hold mutex_.) foldLocked counts `add` under `category`; markFullLocked makes
  // later ones of `category` fold too (what was folded elsewhere came after what was kept).
  void foldLocked(const std::string& category, Folded add);
  void markFullLocked(const std::string& category);

  mutable std::mutex mutex_;
  std::vector<Diagnostic> items_;
  std::map<std::string, size_t, std::less<>> kept_;  // per category (as given)
  std::map<std::string, Folded> folded_;             // per category (printable)
};

// The diagnostics of a file read as one kind (OBJ, MTL): all of `local` when it was that kind
// (`wasKind`, or nothing to say), else the single warning `notKind`, which quotes none of the
// file's text (README, Security: /etc/passwd named as an mtllib is never echoed).
void keepOrReplace(Diagnostics& out, const Diagnostics& local, bool wasKind, std::string_view file,
                   const std::string& notKind, std::string_view category);
// keepOrReplace's single warning: `notKind`, then how many lines were not understood.
std::string notKindMessage(std::string_view notKind, size_t notUnderstood);

}  // namespace illum
