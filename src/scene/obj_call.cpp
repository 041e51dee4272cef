// `call file.obj [args]` (§1.3, §5 item 19): the expansion that the OBJ reader parses when the
// text has call statements (obj_parser_internal.h). Called files are found by the asset search
// (scene/asset_search.h) relative to the calling file's directory and read through MappedFile.
#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

#include "core/mapped_file.h"
#include "scene/asset_search.h"
#include "scene/obj_parser_internal.h"
#include "scene/text_encoding.h"
#include "scene/text_lexer.h"

namespace illum::objparse {
namespace {

constexpr int kMaxCallDepth = 16;  // called files nested below the OBJ itself
// A file's first inclusion costs what it holds on disk; every later one copies it again, and
// nested repeats multiply (ten calls of a file that makes ten calls of another ...: a "call
// bomb" of a few lines expands without bound). Repeated inclusions may add up to this much,
// each counted as its text plus kCallCost (the fixed cost of an inclusion: a bomb of 38-byte
// files made millions of them, minutes and GBs before the bytes added up), and so may what
// `$n` arguments add to the text (one 100 KB argument in a file of 20,000 `$1`s gave 2 GB).
constexpr size_t kMaxRepeatedCallBytes = size_t(256) << 20;
constexpr size_t kCallCost = 4096;
size_t gRepeatedCallBytes = kMaxRepeatedCallBytes;  // setObjRepeatedCallLimitForTesting

class CallExpander {
 public:
  CallExpander(CallExpansion& x, const std::vector<std::filesystem::path>& allowedRoots) : x_(x) {
    resolver_.confineTo(allowedRoots);
  }

  void run(std::string_view text, std::string_view fileName) {
    namespace fs = std::filesystem;
    x_.files.emplace_back(fileName);
    fs::path top(fileName);
    std::string id = identity(top);
    fileIndex_.emplace(id, 0);
    chain_.push_back(id);
    expand(text, 0, top.parent_path(), 0, {});
  }

 private:
  CallExpansion& x_;
  uint32_t outLine_ = 1;            // expanded line of the next appended text
  std::vector<std::string> chain_;  // files being read, outermost first (recursion guard)
  std::unordered_map<std::string, uint32_t> fileIndex_;
  size_t repeatedBytes_ = 0;  // text of files included more than once (kMaxRepeatedCallBytes)
  bool repeatLimitWarned_ = false;
  const std::vector<Substitution>* subs_ = nullptr;  // those of the text being expanded
  AssetResolver resolver_;  // finds the called files, inside the allowed folders
  std::unordered_map<std::string, bool> isObj_;  // by identity: isObjText of the file's text

  static std::string identity(const std::filesystem::path& p) {
    std::error_code ec;
    std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
    return (ec ? p.lexically_normal() : c).string();
  }

  // Appends text that starts at `fileLine` of `file` (always at the start of a line).
  void append(std::string_view s, uint32_t file, uint32_t fileLine) {
    if (s.empty()) return;
    if (!x_.segments.empty() && x_.segments.back().outLine == outLine_)
      x_.segments.back() = {outLine_, file, fileLine};
    else
      x_.segments.push_back({outLine_, file, fileLine});
    x_.text.append(s);
    outLine_ += uint32_t(std::count(s.begin(), s.end(), '\n'));
  }
  void newline() {
    x_.text.push_back('\n');
    ++outLine_;
  }

  // A warning at `at` (in the statement at `stmt`, line `line` of `file`), told where it falls
  // in the expanded text (`outLine`, for the parser's line order of all warnings).
  void warn(uint32_t file, std::string_view text, const char* stmt, uint32_t line, const char* at,
            uint32_t outLine, std::string message, std::string category = "obj-call") {
    auto pos = lex::locate(text.data(), stmt, line, at);
    x_.diags.push_back({file, pos.line, writtenColumn(*subs_, pos.line, pos.column),
                        std::move(message), std::move(category), outLine});
  }

  // Appends the piece of the text being expanded that starts at its line `fileLine`, with the
  // substitutions on its lines, renumbered to expanded lines.
  void appendPiece(std::string_view s, uint32_t file, uint32_t fileLine) {
    if (s.empty()) return;
    const uint32_t outLine = outLine_;
    append(s, file, fileLine);
    auto first = std::lower_bound(subs_->begin(), subs_->end(), fileLine,
                                  [](const Substitution& u, uint32_t l) { return u.line < l; });
    for (auto it = first; it != subs_->end() && it->line <= fileLine + (outLine_ - outLine); ++it) {
      Substitution shifted = *it;
      shifted.line = outLine + (it->line - fileLine);
      x_.substitutions.push_back(shifted);
    }
  }

  void expand(std::string_view text, uint32_t file, const std::filesystem::path& dir, int depth,
              const std::vector<Substitution>& subs) {
    const std::vector<Substitution>* outer = subs_;
    subs_ = &subs;
    expandText(text, file, dir, depth);
    subs_ = outer;
  }

  void expandText(std::string_view text, uint32_t file, const std::filesystem::path& dir,
                  int depth) {
    const char* b = text.data();
    const char* e = b + text.size();
    const char* p = b;
    const char* piece = b;  // start of the text not appended yet
    uint32_t line = 1, pieceLine = 1;
    while (p < e) {
      uint32_t physical = 1;
      bool unterminated = false;
      const char* le = lex::logicalLineEnd(p, e, physical, unterminated);
      const char* next = le < e ? le + 1 : e;
      const char* q = p;
      std::string_view kw = lex::nextToken(q, le);
      if (unterminated && (kw == "call" || depth > 0)) {
        // The file's end closes the statement (the parser would join the next file's text).
        warn(file, text, p, line, le, outLine_ + (line - pieceLine),
             "line continuation '\\' at end of file", "obj-syntax");
      }
      if (kw == "call") {
        appendPiece({piece, size_t(next - piece)}, file, pieceLine);
        if (next == e && (e == b || e[-1] != '\n')) newline();
        if (unterminated) newline();  // an empty line ends the continuation
        call(text, file, kw.data(), q, le, line, dir, depth);
        piece = next;
        pieceLine = line + physical;
      } else if (unterminated && depth > 0) {
        appendPiece({piece, size_t(next - piece)}, file, pieceLine);
        if (e[-1] != '\n') newline();
        newline();
        piece = next;
        pieceLine = line + physical;
      }
      line += physical;
      p = next;
    }
    appendPiece({piece, size_t(e - piece)}, file, pieceLine);
    if (depth > 0 && piece < e && e[-1] != '\n') newline();
  }

  // Executes the call statement starting at `stmt` (arguments in [args, le)).
  void call(std::string_view text, uint32_t file, const char* stmt, const char* args,
            const char* le, uint32_t line, const std::filesystem::path& dir, int depth) {
    namespace fs = std::filesystem;
    std::vector<std::string_view> toks;
    lex::tokenize(args, le, toks);
    // The call's warnings fall after its line, before the called file's text (at outLine_).
    const uint32_t callLine = outLine_ - 1;
    auto fail = [&](const char* at, std::string message) {
      warn(file, text, stmt, line, at, callLine, std::move(message));
    };
    if (toks.empty()) return fail(stmt, "'call' without a file name ignored");
    // §4.10 (lex::fileNames): the first file name is the called file; the tokens after the ones
    // it spans are the arguments, as written.
    const std::string joined = lex::join(toks, 0, toks.size());
    const std::vector<lex::FileName> names = lex::fileNames(joined);
    if (names.empty()) return fail(stmt, "'call' without a file name ignored");
    const std::string& name = names[0].name;
    size_t nameToks = 0;
    for (size_t offset = 0; nameToks < toks.size() && offset < names[0].end; ++nameToks)
      offset += toks[nameToks].size() + 1;
    const char* at = toks[0].data();
    std::string ext = lex::toLower(fs::path(name).extension().string());
    if (ext == ".mod")
      return fail(at, fmt::format("'call {}': .mod files (binary, undocumented) cannot be read; "
                                  "skipped (§1.3)",
                                  quotedPath(name)));
    if (ext != ".obj")
      return fail(at, fmt::format("'call {}': the called file must be a .obj file (the extension "
                                  "is mandatory, §1.3); skipped",
                                  quotedPath(name)));
    if (depth >= kMaxCallDepth)
      return fail(at, fmt::format("'call {}': calls nested deeper than {} files; skipped",
                                  quotedPath(name), kMaxCallDepth));
    // Relative to the calling file's directory, then its base name there, then without regard
    // to case (§4.10).
    const std::optional<fs::path> where = resolver_.find(name, {dir});
    if (!where)
      return fail(at, fmt::format("called file '{}' {}; statement skipped", quotedPath(name),
                                  resolver_.whyNotFound()));
    const fs::path found = where->lexically_normal();
    std::string id = identity(found);
    if (std::find(chain_.begin(), chain_.end(), id) != chain_.end())
      return fail(at, fmt::format("'call {}': file is already being read (recursive call); "
                                  "skipped",
                                  quotedPath(name)));
    MappedFile called;
    if (called.open(found) != MappedFile::Status::Ok)
      return fail(at,
                  fmt::format("cannot read called file '{}'; skipped", quotedPath(found.string())));
    if (const std::string wide = wideEncodingOfText(called.text().substr(0, 64)); !wide.empty())
      return fail(at, fmt::format("called file '{}' is {}; statement skipped",
                                  quotedPath(found.string()), wideEncodingAdvice(wide, "OBJ")));
    auto overBudget = [&] {
      if (repeatLimitWarned_) return;
      repeatLimitWarned_ = true;
      fail(at, fmt::format("'call {}': repeated calls and call arguments add up to over {} "
                           "bytes of text; this and every later repeated call skipped",
                           quotedPath(name), gRepeatedCallBytes));
    };
    if (fileIndex_.count(id) &&
        (repeatedBytes_ > gRepeatedCallBytes ||
         (repeatedBytes_ += called.text().size() + kCallCost) > gRepeatedCallBytes))
      return overBudget();
    auto [it, inserted] = fileIndex_.try_emplace(id, uint32_t(x_.files.size()));
    if (inserted) x_.files.push_back(found.string());
    const uint32_t callee = it->second;
    if (!isObjFile(id, called.text(), callee, callLine)) return;
    std::vector<std::string_view> argv(toks.begin() + ptrdiff_t(nameToks), toks.end());
    std::vector<Substitution> subs;
    // What the arguments may add to the text: the rest of the budget.
    const size_t growth = gRepeatedCallBytes - std::min(repeatedBytes_, gRepeatedCallBytes);
    const std::string_view calledText = lex::stripBom(called.text());
    std::string body;
    std::vector<bool> used(argv.size(), false);
    if (!substitute(calledText, argv, callee, fmt::format("{}:{}", x_.files[file], line), subs,
                    calledText.size() + growth, body, used))
      return overBudget();
    // An argument the file never asks for ($n) is most likely a mistake in the call (§1.3).
    std::string unused;  // the first four, "$2, $4"
    size_t unusedCount = 0, firstUnused = 0;
    for (size_t k = 0; k < used.size(); ++k) {
      if (used[k]) continue;
      if (unusedCount == 0) firstUnused = k;
      if (++unusedCount <= 4) unused += fmt::format("{}${}", unusedCount > 1 ? ", " : "", k + 1);
    }
    if (unusedCount > 4) unused += fmt::format(" and {} more", unusedCount - 4);
    if (unusedCount)
      fail(argv[firstUnused].data(),
           fmt::format("'call {}': {} of its {} argument(s) not used: the file has no {}; "
                       "ignored",
                       quotedPath(name), unusedCount, used.size(), unused));
    repeatedBytes_ += body.size() - std::min(body.size(), calledText.size());
    chain_.push_back(id);
    expand(body, callee, found.parent_path(), depth + 1, subs);
    chain_.pop_back();
  }

  // README, Security: a called file with no OBJ statement (say a symlink to /etc/passwd) is not
  // included; its first call gives the one warning that quotes none of it, as the top-level
  // OBJ's does (parseObjText).
  bool isObjFile(const std::string& id, std::string_view text, uint32_t callee, uint32_t callLine) {
    auto [it, first] = isObj_.try_emplace(id, true);
    if (!first) return it->second;
    Diagnostics local;
    it->second = isObjText(lex::stripBom(text), x_.files[callee], local) || local.empty();
    if (!it->second)
      x_.diags.push_back({callee, 0, 0, notKindMessage(kNotObjMessage, local.warningCount()),
                          "obj-not-obj", callLine});
    return it->second;
  }

  // Shell-style `$n` (n = 1, 2, ... a run of digits) -> the call's n-th argument, or nothing
  // (warned once per call); `$0`, `$` before anything else stay as written (§1.3).
  // `subs` receives where each replacement went (the columns of the file as written, for the
  // warnings about the text: lines keep their numbers, arguments hold no line break), and
  // `used` (one per argument) which arguments some `$n` asked for.
  // False (out incomplete) when the text would grow beyond `limit` bytes.
  bool substitute(std::string_view body, const std::vector<std::string_view>& argv, uint32_t file,
                  const std::string& site, std::vector<Substitution>& subs, size_t limit,
                  std::string& out, std::vector<bool>& used) {
    out.clear();
    out.reserve(body.size());
    bool warned = false;
    size_t i = 0;
    uint32_t line = 1;
    size_t lineStart = 0, outLineStart = 0;  // offsets of the current line in body and out
    // Moves the line count on to body[i, to), appended to out as it is.
    auto copy = [&](size_t to) {
      for (size_t nl = body.find('\n', i); nl < to; nl = body.find('\n', nl + 1)) {
        ++line;
        lineStart = nl + 1;
        outLineStart = out.size() + (nl + 1 - i);
      }
      out.append(body.substr(i, to - i));
    };
    while (i < body.size()) {
      size_t dollar = body.find('$', i);
      if (dollar == std::string_view::npos) break;
      // The whole run of digits is the number; past nine digits it names no argument (and the
      // token is replaced and quoted whole, not cut after nine digits).
      size_t d = dollar + 1, n = 0;
      for (; d < body.size() && unsigned(body[d] - '0') <= 9; ++d)
        n = n > 99999999 ? SIZE_MAX : n * 10 + size_t(body[d] - '0');
      if (d == dollar + 1 || n == 0) {
        copy(d);
        i = d;
        continue;
      }
      copy(dollar);
      const size_t outStart = out.size();
      if (n <= argv.size()) {
        used[n - 1] = true;
        if (out.size() + argv[n - 1].size() + (body.size() - d) > limit) return false;
        out.append(argv[n - 1]);
      } else if (!warned) {
        warned = true;
        const char* b = body.data();
        auto pos = lex::locate(b, b, 1, b + dollar);
        // (The body is appended from outLine_ on, line for line.)
        x_.diags.push_back(
            {file, pos.line, pos.column,
             fmt::format("'{}' has no argument in the call at {} ({} given); "
                         "replaced by nothing",
                         excerpt(body.substr(dollar, d - dollar)), site, argv.size()),
             "obj-call", outLine_ + pos.line - 1});
      }
      subs.push_back({line, uint32_t(outStart - outLineStart) + 1,
                      uint32_t(out.size() - outLineStart) + 1, uint32_t(dollar - lineStart) + 1,
                      uint32_t(d - lineStart) + 1});
      i = d;
    }
    out.append(body.substr(i));
    return true;
  }
};

}  // namespace

uint32_t writtenColumn(const std::vector<Substitution>& subs, uint32_t line, uint32_t column) {
  auto after = std::upper_bound(subs.begin(), subs.end(), std::pair{line, column},
                                [](std::pair<uint32_t, uint32_t> at, const Substitution& u) {
                                  return at < std::pair{u.line, u.outStart};
                                });
  if (after == subs.begin() || after[-1].line != line) return column;
  const Substitution& u = after[-1];  // the last one starting at or before the column
  return column < u.outEnd ? u.srcStart : u.srcEnd + (column - u.outEnd);
}

CallExpansion expandCalls(std::string_view text, std::string_view fileName,
                          const std::vector<std::filesystem::path>& allowedRoots) {
  CallExpansion calls;
  CallExpander(calls, allowedRoots).run(text, fileName);
  return calls;
}

}  // namespace illum::objparse

namespace illum {

void setObjRepeatedCallLimitForTesting(size_t bytes) {
  objparse::gRepeatedCallBytes = bytes ? bytes : objparse::kMaxRepeatedCallBytes;
}

}  // namespace illum
