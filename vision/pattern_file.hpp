// ARToolKit .patt files <-> PatternSet (start-up only; allocates, never used in the frame loop).
//
// A .patt file holds one pattern as whitespace-separated integers 0..255 (0 = black): 4 orientation blocks, each
// 3 colour planes of side x side values, row by row from the top-left. Block k is the pattern turned k quarter
// turns counter-clockwise (as ARToolKit writes them), block 0 is the pattern upright. side is 16 (ARToolKit 2 and
// the usual trainers) or 32, 48, 64 (ARToolKit 5); finer patterns are averaged down to 16 x 16, and the colour
// planes to grey. The detector matches all four blocks, as ARToolKit does.
//
// Errors name file:line: problem, e.g. "m.patt:17: value 300 outside 0..255".
//
// A family spec names either a coded family ("tag36h11") or pattern files: "patt:a.patt,b.patt" is a family of
// two patterns, ids 0 and 1 in that order.
#pragma once

#include <string>
#include <string_view>

#include "base/image_view.hpp"
#include "vision/pattern.hpp"

namespace arkin::vision {

// Adds the pattern in `text` to `set`; false with `error` set when the text is not a .patt file.
bool parse_patt(std::string_view text, const std::string& display_name, std::string_view pattern_name, PatternSet* set,
                std::string* error);
// Reads `path` and adds its pattern, named after the file (without directory and extension).
bool load_patt_file(const std::string& path, PatternSet* set, std::string* error);

// The .patt text of an upright pattern: 16 x 16, the three colour planes equal, block k turned k quarter turns
// counter-clockwise. parse_patt(format_patt(g)) gives back g exactly.
std::string format_patt(const PatternGrid& upright);

// A picture (any size from 16 x 16 up) averaged down to the 16 x 16 upright grid: each sample is the mean of the
// pixels its square covers, partly covered pixels weighted by their share.
PatternGrid pattern_from_image(ImageView<const Gray8> picture);

// "patt:FILE[,FILE...]" -> the patterns loaded into `set`, returning set->family(); any other spec -> the coded
// family of that name. nullptr with `error` set when a file does not load or the name is unknown.
const MarkerFamily* resolve_family_spec(const std::string& spec, PatternSet* set, std::string* error);

}  // namespace arkin::vision
