#include "core/diagnostics.h"

#include <fmt/format.h>

#include <ostream>

namespace illum {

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

}  // namespace illum
