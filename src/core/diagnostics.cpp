#include "core/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <ostream>
#include <tuple>

#include "core/utf8.h"

namespace illum {

std::string excerpt(std::string_view text, size_t maxChars) {
  std::string out;
  size_t chars = 0, i = 0;
  while (i < text.size()) {
    if (chars == maxChars) {
      out += "...";
      break;
    }
    // A well-formed UTF-8 sequence is kept whole, unless it is a control character.
    const Utf8Sequence seq = utf8SequenceAt(text, i);
    if (seq.length > 0 && !isControlCharacter(seq.code)) {
      out.append(text.substr(i, seq.length));
      i += seq.length;
    } else {
      for (size_t k = 0, n = std::max<size_t>(seq.length, 1); k < n; ++k, ++i)
        out += fmt::format("\\x{:02x}", static_cast<unsigned char>(text[i]));
    }
    ++chars;
  }
  return out;
}

std::string printable(std::string_view text) {
  return excerpt(text, std::numeric_limits<size_t>::max());
}

void Diagnostics::add(Diagnostic d) {
  {
    std::lock_guard lock(mutex_);
    auto it = kept_.find(d.category);
    const bool full = items_.size() >= kKeptTotal ||
                      (!d.category.empty() && it != kept_.end() && it->second >= kKeptPerCategory);
    if (full) {
      // (Counted under its printable name; its file and message are never stored.)
      foldLocked(printable(d.category), {1, d.severity == Severity::Warning ? 1u : 0u});
      return;
    }
    if (!d.category.empty()) {
      if (it == kept_.end()) it = kept_.emplace(d.category, 0).first;
      ++it->second;
    }
  }
  d.file = printable(d.file);
  d.message = printable(d.message);
  d.category = printable(d.category);
  std::lock_guard lock(mutex_);
  items_.push_back(std::move(d));
}

void Diagnostics::warn(std::string_view file, int line, int column, std::string message,
                       std::string_view category) {
  add({Severity::Warning, std::string(file), line, column, std::move(message),
       std::string(category)});
}

void Diagnostics::foldLocked(const std::string& category, Folded add) {
  auto f = folded_.find(category);
  if (f == folded_.end() && folded_.size() >= kFoldedCategories) f = folded_.try_emplace("").first;
  if (f == folded_.end()) f = folded_.try_emplace(category).first;
  f->second.count += add.count;
  f->second.warnings += add.warnings;
}

void Diagnostics::markFullLocked(const std::string& category) {
  auto it = kept_.find(category);
  if (it == kept_.end()) it = kept_.emplace(category, 0).first;
  it->second = std::max(it->second, kKeptPerCategory);
}

void Diagnostics::addFolded(const std::string& category, size_t count) {
  if (count == 0) return;
  std::lock_guard lock(mutex_);
  markFullLocked(category);
  foldLocked(printable(category), {count, count});
}

void Diagnostics::addAll(const Diagnostics& other) {
  if (&other == this) return;
  std::vector<Diagnostic> items;
  std::map<std::string, Folded> folded;
  {
    std::lock_guard lock(other.mutex_);
    items = other.items_;
    folded = other.folded_;
  }
  for (Diagnostic& d : items) add(std::move(d));
  // (Each category's folded ones came after its kept ones, so they stay folded here.)
  std::lock_guard lock(mutex_);
  for (const auto& [category, f] : folded) {
    markFullLocked(category);
    foldLocked(category, f);
  }
}

std::vector<Diagnostic> Diagnostics::all() const {
  std::lock_guard lock(mutex_);
  return items_;
}

std::map<std::string, size_t> Diagnostics::folded() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, size_t> out;
  for (const auto& [category, f] : folded_) out[category] = f.count;
  return out;
}

size_t Diagnostics::warningCount() const {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (const auto& [category, f] : folded_) n += f.warnings;
  for (auto& d : items_) n += d.severity == Severity::Warning;
  return n;
}

bool Diagnostics::empty() const {
  std::lock_guard lock(mutex_);
  return items_.empty() && folded_.empty();
}

std::string Diagnostics::format(const Diagnostic& d) {
  std::string where;
  if (!d.file.empty()) {
    where = d.file;
    if (d.line > 0) where += fmt::format(":{}", d.line);
    if (d.column > 0) where += fmt::format(":{}", d.column);
    where += ": ";
  }
  const char* kind = d.severity == Severity::Error     ? "error"
                     : d.severity == Severity::Warning ? "warning"
                                                       : "note";
  return fmt::format("{}{}: {}", where, kind, d.message);
}

void Diagnostics::print(std::ostream& out, size_t perCategory) const {
  // In file order: each file where its first diagnostic came, its own by line and column (the
  // OBJ parser's chunks add theirs as they finish, out of order). Those of no file keep theirs.
  auto items = all();
  std::map<std::string, size_t> fileRank;
  for (const auto& d : items) fileRank.emplace(d.file, fileRank.size());
  std::stable_sort(items.begin(), items.end(), [&](const Diagnostic& a, const Diagnostic& b) {
    const size_t ra = fileRank.at(a.file), rb = fileRank.at(b.file);
    if (ra != rb) return ra < rb;
    return !a.file.empty() && std::tie(a.line, a.column) < std::tie(b.line, b.column);
  });
  std::map<std::string, size_t> seen;
  for (const auto& d : items) {
    if (!d.category.empty() && ++seen[d.category] > perCategory) continue;
    out << format(d) << '\n';
  }
  const std::map<std::string, size_t> notKept = folded();
  for (const auto& [category, count] : notKept) seen.try_emplace(category, 0);
  for (const auto& [category, count] : seen) {
    const size_t hidden = (count > perCategory ? count - perCategory : 0) +
                          (notKept.count(category) ? notKept.at(category) : 0);
    if (hidden == 0) continue;
    if (category.empty())
      out << fmt::format("note: {} more warnings of other categories not shown\n", hidden);
    else
      out << fmt::format("note: {} more '{}' warnings not shown\n", hidden, category);
  }
}

void keepOrReplace(Diagnostics& out, const Diagnostics& local, bool wasKind, std::string_view file,
                   const std::string& notKind, std::string_view category) {
  if (wasKind || local.empty()) {
    out.addAll(local);
    return;
  }
  out.warn(file, 0, 0, notKindMessage(notKind, local.warningCount()), category);
}

std::string notKindMessage(std::string_view notKind, size_t notUnderstood) {
  return fmt::format("{}; its content is not shown ({} line(s) not understood)", notKind,
                     notUnderstood);
}

}  // namespace illum
