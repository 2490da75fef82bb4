// Debug tool: for every tag of a photograph condition that AprilTag 3 d1 finds and we miss, the stage where it is
// lost (mask, component size, candidate cap, contour length, quad shape, refinement, decode). Host only.
//   detect_misses [--frames N] [condition ...]   (names as photo_scenes.hpp; default steep_sheet tiny_tags; N = 30)
// Also prints, per whole pixel of the tags' mean side, the tags found of those in view. DUMP=1 also prints, for a
// tag lost after quad fitting, its true, traced and refined corners and writes the pixels around it to
// /tmp/miss_<frame>_<id>_<x0>_<y0>.pgm; for a contour that fits no quad, its component's mask.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tests/vision/photo_scenes.hpp"
#include "vision/decode.hpp"
#include "vision/detector.hpp"
#include "vision/quads.hpp"
#include "vision/refine.hpp"
#include "vision/synthetic.hpp"

using namespace arkin;
using namespace arkin::vision;

namespace {

bool near_truth(const MarkerTruth& t, const std::array<Eigen::Vector2d, 4>& c) {
  for (int order = 0; order < 8; ++order) {
    double e = 0.0;
    for (int j = 0; j < 4; ++j) {
      const int k = order < 4 ? (j + order) & 3 : (order - j + 8) & 3;
      e = std::max(e, (c[k] - t.corners[j]).norm());
    }
    if (e < 0.25 * t.side_px) return true;
  }
  return false;
}

Eigen::Vector2d at(const MarkerTruth& t, double u, double v) {  // bilinear in the black square, u,v in 0..1
  return (1 - u) * (1 - v) * t.corners[0] + u * (1 - v) * t.corners[1] + u * v * t.corners[2] +
         (1 - u) * v * t.corners[3];
}

std::int32_t root_at(const DetectorWorkspace& ws, int x, int y) {
  for (std::int32_t i = ws.row_first_run[y]; i < ws.row_first_run[y + 1]; ++i) {
    if (ws.run_x0[i] <= x && x <= ws.run_x1[i]) return ws.parent[i];
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> names;
  int frames = 30;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else {
      names.emplace_back(argv[i]);
    }
  }
  if (names.empty()) names = {"steep_sheet", "tiny_tags"};
  const MarkerFamily& family = *find_family("tag36h11");
  auto detector = std::make_unique<Detector>();
  (void)make_detector(family, DetectorParams{}, detector.get());
  auto ws = std::make_unique<DetectorWorkspace>(1920, 1080);
  auto synth = std::make_unique<SyntheticWorkspace>();
  apriltag_family_t* tf = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, tf);
  td->nthreads = 1;
  td->quad_decimate = 1.0f;
  std::vector<Gray8> pixels(arkin::limits::kMaxFramePixels);
  const int cells = family.cells_per_side();
  for (int c = 0; c < static_cast<int>(photo::Condition::kCount); ++c) {
    const auto condition = static_cast<photo::Condition>(c);
    bool wanted = false;
    for (const std::string& n : names) wanted |= n == photo::name(condition);
    if (!wanted) continue;
    std::map<std::string, int> stages;
    int ours_total = 0, april_total = 0;
    std::map<int, std::pair<int, int>> by_side;  // floor(side px) -> found, in view
    for (int i = 0; i < photo::frame_count(condition, frames); ++i) {
      SyntheticScene scene;
      photo::make_photo_scene(condition, family, i, &scene);
      const int w = scene.camera.width, h = scene.camera.height;
      ImageView<Gray8> frame(pixels.data(), w, h);
      SyntheticTruth truth;
      (void)render_synthetic(scene, *synth, frame, &truth);
      const Detections& found = detect(*detector, *ws, frame);
      image_u8_t im{w, h, w, pixels.data()};
      zarray_t* dets = apriltag_detector_detect(td, &im);
      const std::vector<std::int32_t> cands(ws->candidates, ws->candidates + ws->candidate_count);
      const std::vector<QuadCandidate> quads(ws->quads.begin(), ws->quads.end());
      for (const MarkerTruth& t : truth) {
        if (!t.in_frame) continue;
        bool ours = false, april = false;
        for (const Detection& d : found.markers) ours |= d.id == t.id && near_truth(t, d.corners);
        for (int k = 0; k < zarray_size(dets); ++k) {
          apriltag_detection_t* det;
          zarray_get(dets, k, &det);
          std::array<Eigen::Vector2d, 4> q;
          for (int j = 0; j < 4; ++j) q[j] = {det->p[j][0] - 0.5, det->p[j][1] - 0.5};
          april |= det->id == t.id && near_truth(t, q);
        }
        ours_total += ours;
        by_side[static_cast<int>(t.side_px)].first += ours ? 1 : 0;
        ++by_side[static_cast<int>(t.side_px)].second;
        april_total += april;
        if (ours) continue;
        std::string stage;
        // A fitted quad near the truth: lost after quad fitting.
        const QuadCandidate* quad = nullptr;
        for (const QuadCandidate& q : quads) {
          if (near_truth(t, q.corners)) quad = &q;
        }
        if (quad != nullptr) {
          QuadCandidate copy = *quad;
          const Refinement r = refine_quad(frame, cells, copy);
          DecodeResult dr;
          const bool ok = decode_quad(*detector, frame, copy, &dr, true);
          if (std::getenv("DUMP") != nullptr) {
            std::printf("    truth:");
            for (const auto& c : t.corners) std::printf(" (%.2f %.2f)", c.x(), c.y());
            std::printf("\n    traced:");
            for (const auto& c : quad->corners) std::printf(" (%.2f %.2f)", c.x(), c.y());
            std::printf("\n    refined:");
            for (const auto& c : copy.corners) std::printf(" (%.2f %.2f)", c.x(), c.y());
            std::printf(" (%d)\n", static_cast<int>(r));
            double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
            for (const auto& c : t.corners) {
              x0 = std::min(x0, c.x()), x1 = std::max(x1, c.x()), y0 = std::min(y0, c.y()), y1 = std::max(y1, c.y());
            }
            const int wx0 = std::max(0, static_cast<int>(x0) - 12), wy0 = std::max(0, static_cast<int>(y0) - 12);
            const int wx1 = std::min(w - 1, static_cast<int>(x1) + 12),
                      wy1 = std::min(h - 1, static_cast<int>(y1) + 12);
            char path[128];
            std::snprintf(path, sizeof path, "/tmp/miss_%d_%d_%d_%d.pgm", i, t.id, wx0, wy0);
            if (FILE* f = std::fopen(path, "wb")) {
              std::fprintf(f, "P5\n%d %d\n255\n", wx1 - wx0 + 1, wy1 - wy0 + 1);
              for (int y = wy0; y <= wy1; ++y) std::fwrite(pixels.data() + y * w + wx0, 1, wx1 - wx0 + 1, f);
              std::fclose(f);
            }
          }
          stage = r == Refinement::kFailed               ? "refine"
                  : ok                                   ? "after-decode(dup/shape?)"
                  : dr.reject == DecodeReject::kContrast ? "decode-contrast"
                  : dr.reject == DecodeReject::kBorder   ? "decode-border"
                                                         : "decode-code";
        } else {
          // The component under the black border ring: sample its cells' centres.
          std::map<std::int32_t, int> votes;
          int clear = 0, samples = 0;
          for (int k = 0; k < cells; ++k) {
            const double f = (k + 0.5) / cells, g = 0.5 / cells;
            const Eigen::Vector2d pts[4] = {at(t, f, g), at(t, 1 - g, f), at(t, f, 1 - g), at(t, g, f)};
            for (const Eigen::Vector2d& p : pts) {
              const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
              if (x < 0 || y < 0 || x >= w || y >= h) continue;
              ++samples;
              const std::int32_t r = root_at(*ws, x, y);
              if (r < 0) {
                ++clear;
              } else {
                ++votes[r];
              }
            }
          }
          std::int32_t best = -1;
          int best_votes = 0;
          for (auto [r, n] : votes) {
            if (n > best_votes) best = r, best_votes = n;
          }
          if (best < 0 || best_votes * 2 < samples) {
            stage = "mask-ring-broken";
          } else {
            const int bw = ws->box_x1[best] - ws->box_x0[best] + 1, bh = ws->box_y1[best] - ws->box_y0[best] + 1;
            double tx0 = 1e9, tx1 = -1e9, ty0 = 1e9, ty1 = -1e9;
            for (const auto& p : t.corners) {
              tx0 = std::min(tx0, p.x()), tx1 = std::max(tx1, p.x()), ty0 = std::min(ty0, p.y()),
              ty1 = std::max(ty1, p.y());
            }
            const bool merged = bw > (tx1 - tx0) + 4 || bh > (ty1 - ty0) + 4;
            bool candidate = false;
            for (std::int32_t k : cands) candidate |= k == best;
            stage = std::string(merged ? "merged-" : "alone-") + (candidate ? "candidate-nonquad" : "not-candidate");
            if (votes.size() > 1) stage += "-split";
            if (candidate) {
              ws->candidates[0] = best;
              ws->candidate_count = 1;
              WorkCounter wc;

              (void)fit_quads(detector->params, *ws, w, h, wc);
              stage += wc.corner_refits ? "-refit" : "";

              if (std::getenv("DUMP") != nullptr) {
                for (int y = ws->box_y0[best] - 1; y <= ws->box_y1[best] + 1; ++y) {
                  for (int x = ws->box_x0[best] - 1; x <= ws->box_x1[best] + 1; ++x) {
                    const int r = root_at(*ws, x, y);
                    std::putchar(r == best ? '#' : r >= 0 ? 'o' : '.');
                  }
                  std::putchar('\n');
                }
              }
            }
            std::printf("  %s frame %d id %d side %.1f: box %dx%d vs tag %.0fx%.0f, %s%s\n", photo::name(condition), i,
                        t.id, t.side_px, bw, bh, tx1 - tx0, ty1 - ty0, stage.c_str(), april ? " (AprilTag finds)" : "");
          }
        }
        if (quad != nullptr || stage == "mask-ring-broken") {
          std::printf("  %s frame %d id %d side %.1f: %s%s\n", photo::name(condition), i, t.id, t.side_px,
                      stage.c_str(), april ? " (AprilTag finds)" : "");
        }
        ++stages[stage + (april ? " [april]" : "")];
      }
      apriltag_detections_destroy(dets);
    }
    std::printf("%s: ours %d, AprilTag d1 %d\n", photo::name(condition), ours_total, april_total);
    for (auto& [s, n] : stages) std::printf("    %-40s %d\n", s.c_str(), n);
    std::printf("  side px: found / in view\n");
    for (auto& [side, n] : by_side) std::printf("    %3d  %d / %d\n", side, n.first, n.second);
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(tf);
  return 0;
}
