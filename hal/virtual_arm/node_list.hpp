// "--nodes 1-6" / "--nodes 1,3,5" / "--nodes 2-4,7": a node-id list for the command lines.
#pragma once

#include <string>
#include <vector>

namespace arkin::hal {

// Empty error on success; ids are 1..127, unique, at most `max_count`.
std::string parse_node_list(const std::string& text, std::size_t max_count, std::vector<int>& ids);

}  // namespace arkin::hal
