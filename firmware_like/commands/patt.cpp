// `arkin patt`: ARToolKit pattern files (vision/pattern_file.hpp).
//   arkin patt --from picture.png --out p.patt   the picture (the pattern alone, no border) as a 16 x 16 .patt
//   arkin patt a.patt r.patt ...                 check patterns: a preview of each, and how well they can be told
//                                                apart; exit status 1 when two patterns (or two orientations of
//                                                one) correlate above --min-confidence and so could be mistaken
// Pictures are read with OpenCV (host edge), converted to grey.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "hal/camera/image_file.hpp"
#include "vision/detector.hpp"
#include "vision/pattern_file.hpp"

namespace arkin_patt_command {  // named: `arkin` is a unity build (CMakeLists.txt)

struct Options {
  std::string from;
  std::string out;
  double min_confidence = arkin::vision::DetectorParams{}.min_pattern_confidence;
  std::vector<std::string> files;
};

int make_patt(const Options& o) {
  std::string problem;
  const cv::Mat picture = arkin::hal::read_image(o.from, cv::IMREAD_GRAYSCALE, problem);
  if (picture.empty()) {
    std::fprintf(stderr, "arkin patt: --from: %s\n", problem.c_str());
    return 1;
  }
  if (picture.cols < arkin::vision::limits::kPatternSide || picture.rows < arkin::vision::limits::kPatternSide) {
    std::fprintf(stderr, "arkin patt: %s: cannot read the picture or it is smaller than 16 x 16\n", o.from.c_str());
    return 1;
  }
  const arkin::ImageView<const arkin::Gray8> view(picture.ptr<arkin::Gray8>(0), picture.cols, picture.rows,
                                                  static_cast<int>(picture.step[0]));
  const arkin::vision::PatternGrid grid = arkin::vision::pattern_from_image(view);
  // The pattern must be matchable: the same check the loader makes.
  auto check = std::make_unique<arkin::vision::PatternSet>();
  if (const arkin::Status s = check->add_upright(grid, "picture"); !s.is_ok()) {
    std::fprintf(stderr, "arkin patt: %s: %s\n", o.from.c_str(), s.message());
    return 1;
  }
  std::ofstream out(o.out);
  out << arkin::vision::format_patt(grid);
  if (!out) {
    std::fprintf(stderr, "arkin patt: cannot write %s\n", o.out.c_str());
    return 1;
  }
  return 0;
}

// Largest correlation between view (a, ka) and any view of b, skipping b's view kb_skip (-1: none).
double similarity(const arkin::vision::PatternSet& set, int a, int ka, int b, int kb_skip) {
  double best = -1.0;
  for (int kb = 0; kb < 4; ++kb) {
    if (kb == kb_skip) continue;
    best = std::max<double>(best, arkin::vision::correlation(set.normalised_view(a, ka), set.normalised_view(b, kb)));
  }
  return best;
}

int check_patterns(const Options& o) {
  auto set = std::make_unique<arkin::vision::PatternSet>();
  for (const std::string& path : o.files) {
    std::string error;
    if (!arkin::vision::load_patt_file(path, set.get(), &error)) {
      std::fprintf(stderr, "arkin patt: %s\n", error.c_str());
      return 1;
    }
  }
  static const char kRamp[] = "@%#*+=-:. ";  // dark to light
  bool confusable = false;
  for (int id = 0; id < set->count(); ++id) {
    // Orientation: each view against the pattern's other views.
    double self = -1.0;
    for (int k = 0; k < 4; ++k) self = std::max(self, similarity(*set, id, k, id, k));
    std::printf("id %d: %s, orientation %s (%.3f with itself turned)\n", id, set->name(id),
                self >= o.min_confidence ? "AMBIGUOUS" : "unique", self);
    confusable = confusable || self >= o.min_confidence;
    for (int r = 0; r < arkin::vision::limits::kPatternSide; ++r) {
      std::printf("  ");
      for (int c = 0; c < arkin::vision::limits::kPatternSide; ++c) {
        const int grey = set->upright(id)[arkin::vision::pattern_index(r, c)];
        const char ch = kRamp[grey * 9 / 255];
        std::printf("%c%c", ch, ch);
      }
      std::printf("\n");
    }
  }
  for (int a = 0; a < set->count(); ++a) {
    for (int b = a + 1; b < set->count(); ++b) {
      // Every view of a against every view of b: trained files' blocks are not exact turns of each other.
      double s = -1.0;
      for (int ka = 0; ka < 4; ++ka) s = std::max(s, similarity(*set, a, ka, b, -1));
      std::printf("%s ~ %s: %.3f%s\n", set->name(a), set->name(b), s,
                  s >= o.min_confidence ? "  COULD BE MISTAKEN for each other" : "");
      confusable = confusable || s >= o.min_confidence;
    }
  }
  return confusable ? 1 : 0;
}

int run(const Options& o) {
  if (!(o.min_confidence >= 0.0 && o.min_confidence <= 1.0)) {
    std::fprintf(stderr, "arkin patt: --min-confidence must be within 0..1\n");
    return 2;
  }
  if (!o.from.empty()) {
    if (o.out.empty()) {
      std::fprintf(stderr, "arkin patt: --from needs --out FILE.patt\n");
      return 2;
    }
    return make_patt(o);
  }
  if (o.files.empty()) {
    std::fprintf(stderr, "arkin patt: give .patt files to check, or --from PICTURE --out FILE.patt\n");
    return 2;
  }
  return check_patterns(o);
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--from", o->from, "picture of the pattern (the inner half of the marker, no border)");
  app.add_option("--out", o->out, "the .patt file to write (with --from)");
  app.add_option("--min-confidence", o->min_confidence, "the detector's acceptance threshold, for the checks")
      ->check(arkin::cli::between(0, 1))
      ->capture_default_str();
  app.add_option("files", o->files, ".patt files to check");
  return [o] { return run(*o); };
}

const bool registered =
    arkin::cli::register_command({"patt", "make ARToolKit .patt pattern files from pictures, and check them", setup});

}  // namespace arkin_patt_command
