// `arkin marker`: printable markers.
//   arkin marker --family tag36h11 --id 3 --size-mm 50 --out m3.png          one marker with its quiet zone
//   arkin marker --family tag36h11 --ids 0-11 --size-mm 50 --sheet sheet.svg  an A4 sheet (.svg or .png)
//   arkin marker --family patt:a.patt,r.patt --id 1 --size-mm 80 --out r.png  ARToolKit pattern markers
// --size-mm is the black square's side (what --marker-size / side_m means elsewhere). Every marker gets a
// one-cell white quiet zone; sheets add the id under each marker and a 100 mm scale line to check the print.
// PNGs are written at --dpi (default 300) through OpenCV imgcodecs (host edge).
// Multi-marker boards (vision/board_file.hpp):
//   arkin marker --board board.toml                                 the board's markers, sides and places
//   arkin marker --board board.toml --sheet board.svg               the printable board to scale (flat boards)
//   arkin marker --board board.toml --calib cam.yaml IMAGE...       the board pose in each image: T_cam_board,
//                                                                   markers used / rejected, reprojection RMS
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "vision/board.hpp"
#include "vision/board_file.hpp"
#include "vision/calibration_file.hpp"
#include "vision/detector.hpp"
#include "vision/families.hpp"
#include "vision/pattern_file.hpp"

namespace arkin_marker_command {  // named: `arkin` is a unity build (CMakeLists.txt)

struct Options {
  std::string family = "tag36h11";
  int id = -1;
  std::string ids;
  double size_mm = 50.0;
  double dpi = 300.0;
  std::string out;
  std::string sheet;
  std::string board;
  std::string calib;
  std::vector<std::string> images;
};

// Print squares (MarkerFamily::print_squares) of the quiet zone: one cell wide.
int quiet_squares(const arkin::vision::MarkerFamily& f) {
  return f.print_squares() / f.cells_per_side();
}

// Grey of print square (r, c) of the black square, r, c in [-quiet, squares + quiet): the quiet zone is white.
int grey_at(const arkin::vision::MarkerFamily& f, int id, int r, int c) {
  const int squares = f.print_squares();
  if (r < 0 || c < 0 || r >= squares || c >= squares) return 255;
  return f.printed_grey(id, r, c);
}

// Draws marker `id` with its quiet zone into `img` at (x0, y0), `cell_px` per cell.
void draw_marker(cv::Mat& img, const arkin::vision::MarkerFamily& f, int id, double x0, double y0, double cell_px) {
  const int quiet = quiet_squares(f), squares = f.print_squares();
  const double square_px = cell_px / quiet;
  for (int r = -quiet; r < squares + quiet; ++r) {
    for (int c = -quiet; c < squares + quiet; ++c) {
      const int ax = static_cast<int>(std::lround(x0 + (c + quiet) * square_px));
      const int bx = static_cast<int>(std::lround(x0 + (c + quiet + 1) * square_px));
      const int ay = static_cast<int>(std::lround(y0 + (r + quiet) * square_px));
      const int by = static_cast<int>(std::lround(y0 + (r + quiet + 1) * square_px));
      cv::rectangle(img, cv::Rect(ax, ay, bx - ax, by - ay), cv::Scalar(grey_at(f, id, r, c)), cv::FILLED);
    }
  }
}

// The black square's non-white print squares as SVG rectangles, its top-left at (x0, y0), `side` wide.
void svg_marker(std::ofstream& svg, const arkin::vision::MarkerFamily& f, int id, double x0, double y0, double side) {
  const int squares = f.print_squares();
  const double square = side / squares;
  for (int r = 0; r < squares; ++r) {
    for (int c = 0; c < squares; ++c) {
      const int grey = grey_at(f, id, r, c);
      if (grey == 255) continue;
      svg << "<rect x=\"" << x0 + c * square << "\" y=\"" << y0 + r * square << "\" width=\"" << square
          << "\" height=\"" << square << "\" fill=\"";
      if (grey == 0) {
        svg << "black";
      } else {
        svg << "rgb(" << grey << "," << grey << "," << grey << ")";
      }
      svg << "\" shape-rendering=\"crispEdges\"/>\n";
    }
  }
}

// "tag36h11 id 3", or the pattern's name for pattern markers.
std::string marker_label(const arkin::vision::MarkerFamily& f, int id) {
  if (f.patterns != nullptr) return std::string("pattern ") + f.patterns->name(id) + " (id " + std::to_string(id) + ")";
  return std::string(f.name) + " id " + std::to_string(id);
}

bool parse_ids(const std::string& text, int count, std::vector<int>* out, std::string* error) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = text.substr(pos, comma - pos);
    int a = -1, b = -1;
    char dash = 0;
    const int n = std::sscanf(item.c_str(), "%d%c%d", &a, &dash, &b);
    if (n == 1) b = a;
    if (!(n == 1 || (n == 3 && dash == '-')) || a < 0 || b < a || b >= count) {
      *error =
          "--ids: expected ids or ranges like 0-11,20 within 0.." + std::to_string(count - 1) + ", got '" + item + "'";
      return false;
    }
    for (int i = a; i <= b; ++i) out->push_back(i);
    pos = comma + 1;
  }
  return !out->empty();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int write_sheet_svg(const Options& o, const arkin::vision::MarkerFamily& f, const std::vector<int>& ids) {
  std::ofstream svg(o.sheet);
  const double page_w = 210.0, page_h = 297.0, margin = 15.0;
  const int cells = f.cells_per_side();
  const double cell = o.size_mm / cells, block = o.size_mm + 2.0 * cell, pitch_x = block + 8.0, pitch_y = block + 12.0;
  const int per_row = std::max(1, static_cast<int>((page_w - 2 * margin + 8.0) / pitch_x));
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"210mm\" "
         "height=\"297mm\" viewBox=\"0 0 210 297\">\n<rect width=\"210\" height=\"297\" fill=\"white\"/>\n";
  int placed = 0;
  for (int id : ids) {
    const int row = placed / per_row, column = placed % per_row;
    const double x0 = margin + column * pitch_x, y0 = margin + row * pitch_y;
    if (y0 + pitch_y > page_h - 30.0) break;  // one page: what does not fit is reported below
    svg_marker(svg, f, id, x0 + cell, y0 + cell, o.size_mm);
    svg << "<text x=\"" << x0 + cell << "\" y=\"" << y0 + block + 5.0
        << "\" font-family=\"sans-serif\" font-size=\"4\">" << marker_label(f, id) << " (" << o.size_mm
        << " mm)</text>\n";
    ++placed;
  }
  const double ly = page_h - 20.0;
  svg << "<line x1=\"" << margin << "\" y1=\"" << ly << "\" x2=\"" << margin + 100.0 << "\" y2=\"" << ly
      << "\" stroke=\"black\" stroke-width=\"0.5\"/>\n<text x=\"" << margin << "\" y=\"" << ly + 6.0
      << "\" font-family=\"sans-serif\" font-size=\"4\">scale: this line is 100 mm</text>\n</svg>\n";
  if (!svg) {
    std::fprintf(stderr, "arkin marker: cannot write %s\n", o.sheet.c_str());
    return 1;
  }
  if (placed < static_cast<int>(ids.size())) {
    std::fprintf(stderr, "arkin marker: %d of %zu markers fit on the page\n", placed, ids.size());
  }
  return 0;
}

int write_sheet_png(const Options& o, const arkin::vision::MarkerFamily& f, const std::vector<int>& ids) {
  const double px_per_mm = o.dpi / 25.4;
  const int w = static_cast<int>(std::lround(210.0 * px_per_mm)), h = static_cast<int>(std::lround(297.0 * px_per_mm));
  cv::Mat page(h, w, CV_8UC1, cv::Scalar(255));
  const int cells = f.cells_per_side();
  const double cell_mm = o.size_mm / cells, block = o.size_mm + 2.0 * cell_mm;
  const double pitch_x = block + 8.0, pitch_y = block + 12.0, margin = 15.0;
  const int per_row = std::max(1, static_cast<int>((210.0 - 2 * margin + 8.0) / pitch_x));
  int placed = 0;
  for (int id : ids) {
    const int row = placed / per_row, column = placed % per_row;
    const double x0 = margin + column * pitch_x, y0 = margin + row * pitch_y;
    if (y0 + pitch_y > 297.0 - 30.0) break;
    draw_marker(page, f, id, x0 * px_per_mm, y0 * px_per_mm, cell_mm * px_per_mm);
    const std::string label = marker_label(f, id);
    cv::putText(
        page, label,
        cv::Point(static_cast<int>((x0 + cell_mm) * px_per_mm), static_cast<int>((y0 + block + 5.0) * px_per_mm)),
        cv::FONT_HERSHEY_SIMPLEX, 0.012 * o.dpi / 10.0, cv::Scalar(0), std::max(1, static_cast<int>(o.dpi / 150)));
    ++placed;
  }
  const int ly = static_cast<int>(std::lround((297.0 - 20.0) * px_per_mm));
  cv::line(page, cv::Point(static_cast<int>(margin * px_per_mm), ly),
           cv::Point(static_cast<int>((margin + 100.0) * px_per_mm), ly), cv::Scalar(0),
           std::max(1, static_cast<int>(o.dpi / 100)));
  cv::putText(page, "scale: this line is 100 mm",
              cv::Point(static_cast<int>(margin * px_per_mm), ly + static_cast<int>(6 * px_per_mm)),
              cv::FONT_HERSHEY_SIMPLEX, 0.012 * o.dpi / 10.0, cv::Scalar(0),
              std::max(1, static_cast<int>(o.dpi / 150)));
  if (!cv::imwrite(o.sheet, page)) {
    std::fprintf(stderr, "arkin marker: cannot write %s\n", o.sheet.c_str());
    return 1;
  }
  if (placed < static_cast<int>(ids.size())) {
    std::fprintf(stderr, "arkin marker: %d of %zu markers fit on the page\n", placed, ids.size());
  }
  return 0;
}

// The flat board as an SVG page (mm): each marker rotated about the board's z onto its place, board x right, y up.
int write_board_svg(const Options& o, const arkin::vision::Board& board) {
  const arkin::vision::MarkerFamily& f = *board.family;
  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  for (const arkin::vision::BoardMarker& m : board.markers) {
    if (std::abs(m.T_board_marker.t.z()) > 1e-6 || std::abs(m.T_board_marker.R(2, 2) - 1.0) > 1e-9) {
      std::fprintf(stderr,
                   "arkin marker: %s: marker %d is not in the board's xy-plane facing +z; only flat boards print\n",
                   o.board.c_str(), m.id);
      return 2;
    }
    const double reach = 0.5 * m.side_m * (f.cells_per_side() + 2.0) / f.cells_per_side() * std::sqrt(2.0);
    x_min = std::min(x_min, m.T_board_marker.t.x() - reach);
    x_max = std::max(x_max, m.T_board_marker.t.x() + reach);
    y_min = std::min(y_min, m.T_board_marker.t.y() - reach);
    y_max = std::max(y_max, m.T_board_marker.t.y() + reach);
  }
  const double margin = 10.0, w = (x_max - x_min) * 1000.0 + 2 * margin, h = (y_max - y_min) * 1000.0 + 2 * margin + 10;
  std::ofstream svg(o.sheet);
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w
      << "mm\" height=\"" << h << "mm\" viewBox=\"0 0 " << w << " " << h << "\">\n<rect width=\"" << w << "\" height=\""
      << h << "\" fill=\"white\"/>\n";
  for (const arkin::vision::BoardMarker& m : board.markers) {
    const double side = m.side_m * 1000.0;
    const double cx = margin + (m.T_board_marker.t.x() - x_min) * 1000.0;
    const double cy = margin + (y_max - m.T_board_marker.t.y()) * 1000.0;  // page y runs down
    const double angle_deg = -std::atan2(m.T_board_marker.R(1, 0), m.T_board_marker.R(0, 0)) * 180.0 / 3.14159265358979;
    svg << "<g transform=\"translate(" << cx << " " << cy << ") rotate(" << angle_deg << ")\">\n";
    svg_marker(svg, f, m.id, -side / 2, -side / 2, side);
    svg << "</g>\n";
  }
  svg << "<text x=\"" << margin << "\" y=\"" << h - 4 << "\" font-family=\"sans-serif\" font-size=\"3\">" << f.name
      << " board " << o.board << ": print at 100 %</text>\n</svg>\n";
  if (!svg) {
    std::fprintf(stderr, "arkin marker: cannot write %s\n", o.sheet.c_str());
    return 1;
  }
  return 0;
}

int run_board(const Options& o) {
  const arkin::vision::BoardLoad load = arkin::vision::load_board_file(o.board);
  if (!load.board) {
    std::fprintf(stderr, "%s", load.errors.c_str());
    return 1;
  }
  const arkin::vision::Board& board = *load.board;
  if (!o.sheet.empty()) {
    if (!ends_with(o.sheet, ".svg")) {
      std::fprintf(stderr, "arkin marker: a board --sheet must end in .svg\n");
      return 2;
    }
    return write_board_svg(o, board);
  }
  if (o.calib.empty()) {
    // cppcheck-suppress invalidPrintfArgType_uint ; size() is std::size_t, which cppcheck takes for unsigned long
    std::printf("board %s: %s, %zu markers\n", o.board.c_str(), board.family->name, board.markers.size());
    for (const arkin::vision::BoardMarker& m : board.markers) {
      std::printf("  id %d side %.4f m at (%.4f, %.4f, %.4f) m\n", m.id, m.side_m, m.T_board_marker.t.x(),
                  m.T_board_marker.t.y(), m.T_board_marker.t.z());
    }
    return 0;
  }
  const arkin::vision::CalibrationLoad calibration = arkin::vision::load_calibration_file(o.calib);
  if (!calibration.ok) {
    std::fprintf(stderr, "arkin marker: %s\n", calibration.error.c_str());
    return 1;
  }
  if (o.images.empty()) {
    std::fprintf(stderr, "arkin marker: --board with --calib needs image files\n");
    return 2;
  }
  auto detector = std::make_unique<arkin::vision::Detector>();
  if (const arkin::Status s = arkin::vision::make_detector(*board.family, {}, detector.get()); !s.is_ok()) {
    std::fprintf(stderr, "arkin marker: %s\n", s.message());
    return 2;
  }
  auto workspace = std::make_unique<arkin::vision::DetectorWorkspace>();
  int failures = 0;
  for (const std::string& path : o.images) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (image.empty() || image.cols != calibration.camera.width || image.rows != calibration.camera.height) {
      std::fprintf(stderr, "arkin marker: %s: cannot read image or its size is not %dx%d (%s)\n", path.c_str(),
                   calibration.camera.width, calibration.camera.height, o.calib.c_str());
      ++failures;
      continue;
    }
    const arkin::ImageView<const arkin::Gray8> view(image.ptr<arkin::Gray8>(0), image.cols, image.rows,
                                                    static_cast<int>(image.step[0]));
    const arkin::vision::Detections& d = arkin::vision::detect(*detector, *workspace, view);
    const arkin::vision::BoardPose p =
        arkin::vision::estimate_board_pose(board, calibration.camera, {d.markers.begin(), d.markers.size()});
    if (!p.ok() && p.status.code() != arkin::StatusCode::kCapacityExceeded) {
      std::printf("%s: no board pose (%s)\n", path.c_str(), p.status.message());
      ++failures;
      continue;
    }
    const Eigen::Quaterniond q = p.T_cam_board.quaternion();
    // cppcheck-suppress invalidPrintfArgType_uint ; size() is std::size_t, which cppcheck takes for unsigned long
    std::printf("%s: T_cam_board t = (%.5f, %.5f, %.5f) m q = (%.6f, %.6f, %.6f, %.6f), rms %.3f px, used %zu [",
                path.c_str(), p.T_cam_board.t.x(), p.T_cam_board.t.y(), p.T_cam_board.t.z(), q.w(), q.x(), q.y(), q.z(),
                p.rms_px, p.used_ids.size());
    for (std::size_t i = 0; i < p.used_ids.size(); ++i) std::printf("%s%d", i ? " " : "", p.used_ids[i]);
    // cppcheck-suppress invalidPrintfArgType_uint ; size() is std::size_t, which cppcheck takes for unsigned long
    std::printf("], rejected %zu [", p.rejected_ids.size());
    for (std::size_t i = 0; i < p.rejected_ids.size(); ++i) std::printf("%s%d", i ? " " : "", p.rejected_ids[i]);
    std::printf("]\n");
  }
  return failures == 0 ? 0 : 1;
}

int run(const Options& o) {
  if (!o.board.empty()) return run_board(o);
  auto patterns = std::make_unique<arkin::vision::PatternSet>();
  std::string error;
  const arkin::vision::MarkerFamily* f = arkin::vision::resolve_family_spec(o.family, patterns.get(), &error);
  if (f == nullptr) {
    std::fprintf(stderr, "arkin marker: %s\n", error.c_str());
    return 2;
  }
  if (!(o.size_mm > 0.0) || !(o.dpi >= 50.0 && o.dpi <= 2400.0)) {
    std::fprintf(stderr, "arkin marker: --size-mm must be > 0 and --dpi within 50..2400\n");
    return 2;
  }
  if (!o.sheet.empty()) {
    std::vector<int> ids;
    const std::string default_ids = "0-" + std::to_string(std::min(f->code_count, 12) - 1);
    if (!parse_ids(o.ids.empty() ? default_ids : o.ids, f->code_count, &ids, &error)) {
      std::fprintf(stderr, "arkin marker: %s\n", error.c_str());
      return 2;
    }
    // The page's layout (A4, 15 mm margins, a quiet-zone cell around each marker, the scale line at the bottom).
    const double block = o.size_mm + 2.0 * o.size_mm / f->cells_per_side();
    const int per_row = static_cast<int>((210.0 - 2 * 15.0 + 8.0) / (block + 8.0));
    const int rows = static_cast<int>((297.0 - 30.0 - 15.0) / (block + 12.0));
    if (per_row < 1 || rows < 1) {
      std::fprintf(stderr,
                   "arkin marker: --size-mm %g does not fit on an A4 sheet (at most %.0f mm for this family); "
                   "nothing written\n",
                   o.size_mm, std::floor(180.0 * f->cells_per_side() / (f->cells_per_side() + 2.0)));
      return 1;
    }
    if (std::string problem = arkin::prepare_output_file(o.sheet, "the marker sheet"); !problem.empty()) {
      std::fprintf(stderr, "arkin marker: %s\n", problem.c_str());
      return 1;
    }
    if (ends_with(o.sheet, ".svg")) return write_sheet_svg(o, *f, ids);
    if (ends_with(o.sheet, ".png")) return write_sheet_png(o, *f, ids);
    std::fprintf(stderr, "arkin marker: --sheet must end in .svg or .png\n");
    return 2;
  }
  if (o.id < 0 || o.id >= f->code_count || o.out.empty()) {
    std::fprintf(stderr, "arkin marker: --id 0..%d and --out FILE.png are required (or --sheet)\n", f->code_count - 1);
    return 2;
  }
  const double cell_px = o.size_mm / f->cells_per_side() * o.dpi / 25.4;
  const int side = static_cast<int>(std::lround(cell_px * (f->cells_per_side() + 2)));
  cv::Mat img(side, side, CV_8UC1, cv::Scalar(255));
  draw_marker(img, *f, o.id, 0.0, 0.0, cell_px);
  if (!cv::imwrite(o.out, img)) {
    std::fprintf(stderr, "arkin marker: cannot write %s\n", o.out.c_str());
    return 1;
  }
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--family", o->family, "marker family, or pattern files patt:a.patt[,b.patt...]")
      ->capture_default_str();
  app.add_option("--id", o->id, "marker id (single marker)");
  app.add_option("--ids", o->ids, "ids for --sheet, e.g. 0-11,20");
  app.add_option("--size-mm", o->size_mm, "black square side, mm")->capture_default_str();
  app.add_option("--dpi", o->dpi, "PNG resolution")->capture_default_str();
  app.add_option("--out", o->out, "output PNG (single marker)");
  app.add_option("--sheet", o->sheet, "printable A4 sheet, .svg or .png (with --board: the board, .svg)");
  app.add_option("--board", o->board, "multi-marker board file (TOML): list it, print it (--sheet) or find it");
  app.add_option("--calib", o->calib, "with --board: camera calibration YAML, to find the board pose in images");
  app.add_option("images", o->images, "with --board --calib: image files");
  return [o] { return run(*o); };
}

const bool registered = arkin::cli::register_command({"marker", "write printable marker images and sheets", setup});

}  // namespace arkin_marker_command
