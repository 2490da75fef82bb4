// generate_code_tables: writes vision/code_tables_generated.cpp from the installed reference libraries.
//
// Host tool (links libapriltag and OpenCV aruco); the realtime core only compiles its output.
// Every code is stored as its n x n payload grid, row-major from the top-left cell, bit (n*n-1 - (row*n+col))
// of a uint64, 1 = white, in the orientation OpenCV's Dictionary::drawMarker draws id 0..N-1 (so corner order
// TL, TR, BR, BL agrees with cv::aruco). AprilTag families come from libapriltag's bit_x/bit_y layout; that
// layout is the OpenCV grid turned by 180 degrees, which the tool checks against cv::aruco's DICT_APRILTAG_*.
//
// Usage: generate_code_tables OUT.cpp   (exit code 1 and a message on any mismatch)
#include <apriltag/apriltag.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <opencv2/aruco.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Family {
  std::string name;        // as users type it (--family)
  std::string identifier;  // C++ name of the array
  int bits_per_side = 0;
  std::vector<std::uint64_t> codes;
  int min_distance = 0;  // over all pairs and all 4 rotations, computed here
};

std::uint64_t rotate_grid_cw(std::uint64_t code, int n) {
  // Cell (r, c) of the result is cell (n-1-c, r) of the input: the picture turned 90 degrees clockwise.
  std::uint64_t out = 0;
  const int nn = n * n;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const int src = (n - 1 - c) * n + r;
      if ((code >> (nn - 1 - src)) & 1U) {
        out |= std::uint64_t{1} << (nn - 1 - (r * n + c));
      }
    }
  }
  return out;
}

std::uint64_t from_cv_bits(const cv::Mat& bits, int n) {
  std::uint64_t code = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      code = (code << 1) | (bits.at<std::uint8_t>(r, c) ? 1U : 0U);
    }
  }
  return code;
}

std::vector<std::uint64_t> from_opencv(cv::aruco::PREDEFINED_DICTIONARY_NAME name, int* n_out) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(name);
  const int n = dictionary->markerSize;
  std::vector<std::uint64_t> codes;
  codes.reserve(static_cast<std::size_t>(dictionary->bytesList.rows));
  for (int id = 0; id < dictionary->bytesList.rows; ++id) {
    codes.push_back(
        from_cv_bits(cv::aruco::Dictionary::getBitsFromByteList(dictionary->bytesList.rowRange(id, id + 1), n), n));
  }
  *n_out = n;
  return codes;
}

bool from_apriltag(apriltag_family_t* tf, int n, cv::aruco::PREDEFINED_DICTIONARY_NAME check, Family* out) {
  out->bits_per_side = n;
  const int nn = n * n;
  for (std::uint32_t id = 0; id < tf->ncodes; ++id) {
    std::uint64_t apriltag_grid = 0;
    for (std::uint32_t i = 0; i < tf->nbits; ++i) {
      const int bit = static_cast<int>((tf->codes[id] >> (tf->nbits - 1 - i)) & 1U);
      const int cell = static_cast<int>((tf->bit_y[i] - 1) * n + (tf->bit_x[i] - 1));
      if (bit) {
        apriltag_grid |= std::uint64_t{1} << (nn - 1 - cell);
      }
    }
    out->codes.push_back(rotate_grid_cw(rotate_grid_cw(apriltag_grid, n), n));
  }
  int cv_n = 0;
  const std::vector<std::uint64_t> reference = from_opencv(check, &cv_n);
  if (cv_n != n || reference != out->codes) {
    std::fprintf(stderr, "generate_code_tables: %s from libapriltag does not match OpenCV's dictionary\n",
                 out->name.c_str());
    return false;
  }
  return true;
}

int min_distance(const Family& f) {
  int best = 64;
  const std::size_t count = f.codes.size();
  for (std::size_t i = 0; i < count; ++i) {
    std::uint64_t rotated = f.codes[i];
    for (int rot = 0; rot < 4; ++rot) {
      for (std::size_t j = 0; j < count; ++j) {
        if (rot == 0 && j == i) {
          continue;
        }
        best = std::min(best, std::popcount(rotated ^ f.codes[j]));
      }
      rotated = rotate_grid_cw(rotated, f.bits_per_side);
    }
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: generate_code_tables OUT.cpp\n");
    return 2;
  }
  std::vector<Family> families;
  {
    Family f{"tag36h11", "kTag36h11", 6, {}, 0};
    apriltag_family_t* tf = tag36h11_create();
    const bool ok = from_apriltag(tf, 6, cv::aruco::DICT_APRILTAG_36h11, &f);
    tag36h11_destroy(tf);
    if (!ok) return 1;
    families.push_back(f);
  }
  {
    Family f{"tag25h9", "kTag25h9", 5, {}, 0};
    apriltag_family_t* tf = tag25h9_create();
    const bool ok = from_apriltag(tf, 5, cv::aruco::DICT_APRILTAG_25h9, &f);
    tag25h9_destroy(tf);
    if (!ok) return 1;
    families.push_back(f);
  }
  const struct {
    const char* name;
    const char* identifier;
    cv::aruco::PREDEFINED_DICTIONARY_NAME cv_name;
  } aruco[] = {{"aruco_4x4_50", "kAruco4x4_50", cv::aruco::DICT_4X4_50},
               {"aruco_5x5_100", "kAruco5x5_100", cv::aruco::DICT_5X5_100},
               {"aruco_6x6_250", "kAruco6x6_250", cv::aruco::DICT_6X6_250}};
  for (const auto& a : aruco) {
    Family f{a.name, a.identifier, 0, {}, 0};
    f.codes = from_opencv(a.cv_name, &f.bits_per_side);
    families.push_back(f);
  }

  std::ostringstream out;
  out << "// clang-format off\n// GENERATED by vision/tools/generate_code_tables.cpp from libapriltag and OpenCV "
         "aruco. Do not edit;\n"
         "// the test vision_code_tables_regenerate_test rebuilds it and compares.\n"
         "// Layout: see vision/families.hpp (row-major payload grid, MSB = top-left cell, 1 = white).\n"
         "#include \"vision/families.hpp\"\n\nnamespace arkin::vision {\nnamespace {\n\n";
  for (Family& f : families) {
    f.min_distance = min_distance(f);
    out << "constexpr std::uint64_t " << f.identifier << "[" << f.codes.size() << "] = {";
    for (std::size_t i = 0; i < f.codes.size(); ++i) {
      if (i % 4 == 0) out << "\n   ";
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, " 0x%016llxULL,", static_cast<unsigned long long>(f.codes[i]));
      out << buffer;
    }
    out << "\n};\n\n";
  }
  out << "}  // namespace\n\nconst MarkerFamily kGeneratedFamilies[] = {\n";
  for (const Family& f : families) {
    out << "    {\"" << f.name << "\", " << f.bits_per_side << ", " << f.min_distance << ", " << f.codes.size() << ", "
        << f.identifier << "},\n";
  }
  out << "};\nconst int kGeneratedFamilyCount = " << families.size() << ";\n\n}  // namespace arkin::vision\n";

  std::ofstream file(argv[1]);
  file << out.str();
  if (!file) {
    std::fprintf(stderr, "generate_code_tables: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
