// Where the program finds its shipped data (scenes, models, patterns, boards): next to an installed program in
// PREFIX/share/arkin (the Debian packages: /usr/share/arkin), in the source tree when it runs from its build tree,
// or in the current folder when that is a checkout (make demo from the repository root). Start-up only.
#pragma once

#include <string>

namespace arkin::data {

// The first of ./relative, the source tree's (for a program in its build tree) and PREFIX/share/arkin/relative
// that exists; else the installed path (so that the message names where it was looked for).
std::string find(const std::string& relative);

// The folder the program runs from (/proc/self/exe's), "" when unknown.
std::string program_folder();

}  // namespace arkin::data
