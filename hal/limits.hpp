// Fixed capacities of the HAL (CAN transport, CANopen master, virtual arm). Node counts come from base/limits.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/limits.hpp"

namespace arkin::hal::limits {

inline constexpr std::size_t kMaxNodes = arkin::limits::kMaxCanNodes;  // drives on one bus (one per joint)
inline constexpr std::size_t kRxQueue = arkin::limits::kCanRxQueue;    // frames buffered per receiver
inline constexpr std::size_t kMaxFilters = 64;                         // CAN_RAW_FILTER entries
inline constexpr std::size_t kMaxLoopbackEndpoints = 4;                // transports on one in-process bus
inline constexpr int kSendRetries = 4;               // immediate re-tries of a send the kernel refused (no sleeps)
inline constexpr std::size_t kDrainPerCycle = 256;   // frames a cycle reads at most (bounded drain)
inline constexpr std::size_t kMaxOdEntries = 96;     // object dictionary entries of one virtual drive
inline constexpr std::size_t kMaxOdObjects = 24;     // records/arrays (indices with sub-indices) of one drive
inline constexpr std::size_t kOdStringPool = 160;    // bytes for one drive's VISIBLE_STRING objects
inline constexpr std::size_t kSdoSegmentedMax = 64;  // bytes of one segmented SDO transfer on the drive

}  // namespace arkin::hal::limits
