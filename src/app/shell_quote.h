// Quoting for the batch scripts `illum farm` writes: any path or argument (spaces, quotes,
// $, #, %, backslashes) must reach the program as it was given.
#pragma once

#include <string>
#include <string_view>

namespace illum {

// A POSIX shell word that expands to exactly `s`: 'single quoted', each ' as '\''.
std::string shellQuote(std::string_view s);

// A value for an `#SBATCH --option=VALUE` line, which sbatch splits itself: in double quotes,
// with \ and " escaped by a backslash (sbatch's directive parser reads \x as x).
std::string sbatchQuote(std::string_view s);

// A file name for sbatch's --output/--error, which expand %j, %A, %a, ...: a literal % is %%.
std::string sbatchFilePattern(std::string_view s);

}  // namespace illum
