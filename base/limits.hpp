// Every fixed capacity of the realtime core, in one place.
// Changing a number here resizes the static workspaces that use it; nothing else grows at run time.
#pragma once

#include <cstddef>

namespace arkin::limits {

// Camera frames of the loop (pixels): 1920 x 1080 (most USB cameras), landscape or portrait. Frame buffers hold
// kMaxFramePixels; the detector workspace is allocated at start-up for the scene's camera (vision/detector.hpp).
inline constexpr int kMaxFrameWidth = 1920;
inline constexpr int kMaxFrameHeight = 1080;
inline constexpr int kMaxFrameSide = kMaxFrameWidth;  // the longer side, in either orientation
inline constexpr std::size_t kMaxFramePixels = std::size_t{kMaxFrameWidth} * kMaxFrameHeight;
// V4L2 capture buffers mmapped at start-up (hal/camera/v4l2_camera.hpp): the driver fills one while the capture
// thread converts another.
inline constexpr int kV4l2Buffers = 4;

// True when a width x height frame fits a max_width x max_height capacity turned either way (a 1080 x 1920
// portrait frame fits 1920 x 1080).
[[nodiscard]] constexpr bool frame_fits(int width, int height, int max_width = kMaxFrameWidth,
                                        int max_height = kMaxFrameHeight) noexcept {
  return width > 0 && height > 0 &&
         ((width <= max_width && height <= max_height) || (width <= max_height && height <= max_width));
}

// Vision, per frame.
inline constexpr std::size_t kMaxComponents = 16384;  // connected components kept by segmentation
inline constexpr std::size_t kMaxQuads = 512;         // candidate quadrilaterals
inline constexpr std::size_t kMaxMarkers = 256;       // decoded markers reported (DetectorParams::max_markers <=)

// Kinematics.
inline constexpr std::size_t kMaxJoints = 8;  // actuated degrees of freedom in one chain
inline constexpr std::size_t kMaxBodies = 16;
inline constexpr std::size_t kMaxIkBranches = 8;  // closed-form solutions enumerated
// Numerical IK restarts: tool poses of the first restart points, computed at model load (48 KB per model), and how
// many of those nearest the target a solve tries first.
inline constexpr std::size_t kIkSeedTable = 1024;
inline constexpr std::size_t kIkSeedCandidates = 32;

// Rendering.
// The whole robot's static mesh store: a CAD robot of 10^6 triangles fits. Only start-up memory follows the
// model's actual size (one arena, MeshVertex 36 bytes, MeshTriangle 12); nothing per frame is sized by these.
inline constexpr std::size_t kMaxMeshVertices = 2097152;
inline constexpr std::size_t kMaxMeshTriangles = 2097152;

// CAN.
inline constexpr std::size_t kMaxCanNodes = 8;
inline constexpr std::size_t kCanRxQueue = 256;  // frames buffered between drains

// Threads hand-over.
inline constexpr std::size_t kTelemetryRing = 1024;

}  // namespace arkin::limits
