#include "core/diagnostics.h"

#include <fmt/format.h>

#include <ostream>

namespace illum {

std::string excerpt(std::string_view text, size_t maxChars) {
  std::string out;
  size_t chars = 0, i = 0;
  while (i < text.size()) {
    if (chars == maxChars) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    // A well-formed UTF-8 sequence is kept whole (overlong forms and surrogates are not).
    size_t len = c < 0x80             ? 1
                 : (c & 0xe0) == 0xc0 ? 2
                 : (c & 0xf0) == 0xe0 ? 3
                 : (c & 0xf8) == 0xf0 ? 4
                                      : 0;
    bool ok = len > 0 && i + len <= text.size();
    for (size_t k = 1; ok && k < len; ++k)
      ok = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
    if (ok && len > 1) {
      uint32_t cp = c & (0x7f >> len);
      for (size_t k = 1; k < len; ++k)
        cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3f);
      static constexpr uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
      ok = cp >= kMin[len] && cp <= 0x10ffff && !(cp >= 0xd800 && cp <= 0xdfff);
    }
    if (ok && len == 1 && (c < 0x20 || c == 0x7f)) ok = false;  // control characters
    if (ok) {
      out.append(text.substr(i, len));
      i += len;
    } else {
      out += fmt::format("\\x{:02x}", c);
      ++i;
    }
    ++chars;
  }
  return out;
}

void Diagnostics::add(Diagnostic d) {
  std::lock_guard lock(mutex_);
  items_.push_back(std::move(d));
}

void Diagnostics::warn(std::string_view file, int line, int column, std::string message,
                       std::string_view category) {
  add({Severity::Warning, std::string(file), line, column, std::move(message),
       std::string(category)});
}

std::vector<Diagnostic> Diagnostics::all() const {
  std::lock_guard lock(mutex_);
  return items_;
}

size_t Diagnostics::warningCount() const {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (auto& d : items_) n += d.severity == Severity::Warning;
  return n;
}

bool Diagnostics::empty() const {
  std::lock_guard lock(mutex_);
  return items_.empty();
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
  auto items = all();
  std::map<std::string, size_t> seen;
  for (const auto& d : items) {
    if (!d.category.empty() && ++seen[d.category] > perCategory) continue;
    out << format(d) << '\n';
  }
  for (const auto& [category, count] : seen) {
    if (count > perCategory)
      out << fmt::format("note: {} more '{}' warnings not shown\n", count - perCategory, category);
  }
}

void keepOrReplace(Diagnostics& out, const Diagnostics& local, bool wasKind, std::string_view file,
                   const std::string& notKind, std::string_view category) {
  if (wasKind || local.empty()) {
    for (Diagnostic& d : local.all()) out.add(std::move(d));
    return;
  }
  out.warn(file, 0, 0,
           fmt::format("{}; its content is not shown ({} line(s) not understood)", notKind,
                       local.warningCount()),
           category);
}

}  // namespace illum
