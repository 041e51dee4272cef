// Quoting for the batch scripts `illum farm` writes and the command lines illum prints: any path
// or argument (spaces, quotes, $, #, %, backslashes) must reach the program as it was given.
#pragma once

#include <string>
#include <string_view>

namespace illum {

// A POSIX shell word that expands to exactly `s`: 'single quoted', each ' as '\''.
std::string shellQuote(std::string_view s);
// `s` as it is when a shell leaves it alone (letters, digits and _@%+=:,./-), else shellQuote.
std::string shellWord(std::string_view s);
// argv as a shell line that runs the same command (the "continue with:" advice after an
// interrupt, the EXR's illum/commandLine), words quoted only where a shell would change them.
std::string shellCommandLine(int argc, const char* const* argv);

// A value for an `#SBATCH --option=VALUE` line, which sbatch splits itself: in double quotes,
// with \ and " escaped by a backslash (sbatch's directive parser reads \x as x).
std::string sbatchQuote(std::string_view s);

// A file name for sbatch's --output/--error, which expand %j, %A, %a, ...: a literal % is %%.
std::string sbatchFilePattern(std::string_view s);

}  // namespace illum
